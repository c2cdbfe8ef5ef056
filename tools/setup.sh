#!/usr/bin/env bash
# Set-up on a fresh Debian 12 machine (as root). Usage:
#   tools/setup.sh demo      install, build, run the main job on a shipped model
#   tools/setup.sh test      install, build (warnings as errors), run the whole test suite,
#                            install the library into build/prefix and build examples/consumer
#                            against it
#   tools/setup.sh sanitize  the test suite again under AddressSanitizer + UBSan
#   tools/setup.sh fuzz      install clang, build the deck reader's fuzz target, fuzz it for
#                            ADAM_FUZZ_SECONDS (default 60); exits non-zero on a finding
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake pkg-config libeigen3-dev libsundials-dev libsuitesparse-dev
          libhdf5-dev libyaml-cpp-dev libopenblas-dev python3 python3-h5py
          python3-numpy python3-matplotlib hdf5-tools pybind11-dev python3-dev libopenmpi-dev
          openmpi-bin libcli11-dev nlohmann-json3-dev libmatio-dev libssl-dev python3-jsonschema)
# The demo builds the CLI alone; the test suite needs GoogleTest.
test_packages=(libgtest-dev)
# Only the fuzz target needs clang; libclang-rt-14-dev (the fuzzer and sanitizer runtimes) is
# merely recommended by clang's packages, so it is named.
fuzz_packages=(clang libclang-rt-14-dev)
jobs=$(nproc)

install_packages() {  # install_packages PACKAGE...
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "adam setup: installing ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

configure() {  # configure DIR [cmake options...]
  local dir=$1; shift
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
}

build() {  # build DIR [cmake options...]
  configure "$@"
  cmake --build "$1" -j"$jobs"
}

# The whole log goes to DIR/ctest.log; the console gets a count every 100 tests, each failed
# test's output and ctest's summary.
run_tests() {  # run_tests DIR
  local log=$1/ctest.log status=0
  ctest --test-dir "$1" --output-on-failure -j"$jobs" 2>&1 | tee "$log" |
    awk '/Test +#[0-9]+:/ { if (++n % 100 == 0) printf "adam tests: %d done\n", n; fflush() }' ||
    status=$?
  awk '/^ *Start +[0-9]+:|^ *[0-9]+\/[0-9]+ Test +#|tests passed, / { failed = 0 }
       /\*\*\*(Failed|Exception|Timeout)|Not Run/ { failed = 1 }
       failed' "$log"
  sed -n '/tests passed, /,$p' "$log"
  echo "adam tests: full log in $log"
  return "$status"
}

# The library installed into DIR/prefix and examples/consumer built against the installed tree
# alone (find_package(adam)), then run on a shipped deck.
check_consumer() {  # check_consumer DIR
  cmake --install "$1" --prefix "$1/prefix" >/dev/null
  cmake -S examples/consumer -B "$1/consumer" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$PWD/$1/prefix" >/dev/null
  cmake --build "$1/consumer" -j"$jobs" >/dev/null
  "$1/consumer/adam_consumer" models/hodges_pierce/hodges_pierce.yaml
}

# The deck reader's libFuzzer target (tests/fuzz) on a corpus seeded with every shipped deck
# and the hand-made ones; it links the lower layers of the GCC build in build/.
fuzz() {
  configure build -DADAM_WERROR=ON
  cmake --build build -j"$jobs" --target adam_models
  cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
    -DADAM_BUILD_DIR="$PWD/build" >/dev/null
  cmake --build build-fuzz -j"$jobs"
  mkdir -p build-fuzz/corpus
  cp models/*/*.yaml tests/fuzz/seeds/*.yaml build-fuzz/corpus/
  # A deck read for more than 10 s is a hang, one allocation over 2 GB a finding; a crash, a
  # sanitizer report, a leak or an escaped exception leaves its input in build-fuzz/ and a
  # non-zero exit. The RSS grows by ~30 MB a minute (memory kept by the ASan allocator; the
  # live heap stays ~30 MB), so an hour's run needs more than libFuzzer's default 2 GB.
  UBSAN_OPTIONS=print_stacktrace=1 build-fuzz/deck_reader_fuzz -dict=tests/fuzz/deck.dict \
    -max_total_time="${ADAM_FUZZ_SECONDS:-60}" -timeout=10 -malloc_limit_mb=2048 \
    -rss_limit_mb=8192 -print_final_stats=1 -print_funcs=0 -artifact_prefix=build-fuzz/ \
    build-fuzz/corpus
}

install_packages "${packages[@]}"
case "${1:-}" in
  test|sanitize) install_packages "${test_packages[@]}" ;;
esac
case "${1:-}" in
  demo)
    configure build -DADAM_WERROR=ON -DADAM_BUILD_TESTS=OFF
    cmake --build build -j"$jobs" --target adam
    ./build/tools/adam run models/hodges_pierce/hodges_pierce.yaml -o hodges_pierce.h5 --json hodges_pierce.json
    ;;
  test)
    build build -DADAM_WERROR=ON -DADAM_BUILD_TESTS=ON
    run_tests build
    check_consumer build
    ;;
  sanitize)
    # -O1 keeps the sanitized build and its run short; the checks need no more.
    # The unit tests of models/ are left out to keep CI within its time: models/ calls no C API
    # itself (LAPACK, SUNDIALS and HDF5 sit behind engine/ and outputs/), its unit tests run in
    # the Release suite, and its code runs here, with Eigen's index checks on, through the CLI
    # on every shipped model.
    build build-asan -DADAM_WERROR=ON -DADAM_SANITIZE=ON -DCMAKE_BUILD_TYPE=None \
      -DCMAKE_CXX_FLAGS=-O1 -DCMAKE_C_FLAGS=-O1 "-DADAM_TEST_LAYERS=engine;inputs;outputs;tools"
    ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 run_tests build-asan
    ;;
  fuzz)
    install_packages "${fuzz_packages[@]}"
    fuzz
    ;;
  *)
    echo "usage: tools/setup.sh demo|test|sanitize|fuzz" >&2
    exit 2
    ;;
esac
