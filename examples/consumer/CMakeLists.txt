# A program that links the installed adam library, as a user's would:
#   cmake -S examples/consumer -B build/consumer -DCMAKE_PREFIX_PATH=<adam's install prefix>
cmake_minimum_required(VERSION 3.20)
project(adam_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(adam 0.1 REQUIRED)
add_executable(adam_consumer main.cc)
target_link_libraries(adam_consumer PRIVATE adam::adam)
