# adam_find_python(VAR MODULE...): the first python3 on PATH or /usr/bin/python3 that imports
# every MODULE, or VAR-NOTFOUND. A pyenv or venv python3 first on PATH may lack Debian's h5py or
# numpy, which the system interpreter has.
function(adam_find_python variable)
  string(REPLACE ";" ", " modules "${ARGN}")
  find_program(ADAM_PATH_PYTHON3 python3)
  foreach(candidate IN ITEMS ${ADAM_PATH_PYTHON3} /usr/bin/python3)
    execute_process(COMMAND ${candidate} -c "import ${modules}" RESULT_VARIABLE status
                    OUTPUT_QUIET ERROR_QUIET)
    if(status EQUAL 0)
      set(${variable} ${candidate} PARENT_SCOPE)
      return()
    endif()
  endforeach()
  set(${variable} ${variable}-NOTFOUND PARENT_SCOPE)
endfunction()
