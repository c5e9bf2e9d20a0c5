#!/bin/sh
# RoboClean quick start on Debian 12, as root (or with sudo):
#   tools/quickstart.sh demo   install what is missing, build, run on the bundled model factory
#   tools/quickstart.sh test   install what is missing, build with ASan/UBSan and run the whole
#                              test suite; run the threaded suites again under ThreadSanitizer;
#                              fuzz every parser (fixed seed and count); then a Release build (as
#                              packagers build) must compile. Warnings are errors in the GCC
#                              builds.
set -eu
cd "$(dirname "$0")/.."
JOBS="${JOBS:-2}"

install_packages() {
  missing=""
  for p in $(grep -v '^#' tools/debian-packages.txt); do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
      missing="$missing $p"
  done
  if [ -n "$missing" ]; then
    echo "quickstart: installing$missing"
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO=sudo
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
  fi
}

# Stage times, printed at the end (also when a stage fails): CI must stay well under its limit.
TIMES=""
stage() { # stage NAME command...
  name="$1"
  shift
  started=$(date +%s)
  status=0
  "$@" || status=$?
  TIMES="$TIMES$(printf '%-34s %5d s' "$name" $(($(date +%s) - started)))
"
  return "$status"
}
print_times() {
  [ -n "$TIMES" ] || return 0
  printf '\nstage times:\n%s' "$TIMES"
  printf '%-34s %5d s\n' "total" $(($(date +%s) - START))
}
START=$(date +%s)

build() { # build DIR [cmake options...]
  dir="$1"
  shift
  cmake -S . -B "$dir" -G Ninja "$@" >/dev/null
  cmake --build "$dir" -j "$JOBS"
}

case "${1:-}" in
  demo)
    install_packages
    build build
    exec tools/demo.sh build
    ;;
  test)
    trap print_times EXIT
    stage "install packages" install_packages
    # One build, with AddressSanitizer and UndefinedBehaviorSanitizer, optimised (-O2: the
    # numeric tests would crawl at -O0); the benchmarks are compiled too, so they cannot rot.
    # A unity build with line tables only (-g1: file:line in the sanitizers' reports, a
    # fraction of full debug info's compile and link time); roboclean_cli opts out of unity
    # (file-local names repeat there).
    stage "ASan+UBSan build" build build-asan -DROBOCLEAN_SANITIZE=ON -DROBOCLEAN_WERROR=ON \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
      -DCMAKE_UNITY_BUILD=ON
    # The waits stretch to match code that runs slower under the sanitizers.
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
      ROBOCLEAN_TEST_TIMEOUT_SCALE="${ROBOCLEAN_TEST_TIMEOUT_SCALE:-2}" \
      stage "ASan+UBSan tests" ctest --test-dir build-asan -j "$JOBS" --output-on-failure
    # The suites that run threads of their own, under ThreadSanitizer.
    stage "ThreadSanitizer build and tests" tools/tsan.sh build-tsan
    # Every parser of outside input under libFuzzer (ASan + UBSan): the committed inputs, then a
    # fixed-seed, fixed-count run per target (tools/fuzz.sh long explores for longer).
    stage "fuzz (seeded, bounded)" tools/fuzz.sh ci
    # Release is what packagers build (-O3 finds warnings -O2 does not): the programs only,
    # file by file as a user builds them.
    stage "Release build" build build-release -DCMAKE_BUILD_TYPE=Release -DROBOCLEAN_WERROR=ON \
      -DROBOCLEAN_BUILD_TESTS=OFF -DROBOCLEAN_BUILD_BENCH=OFF
    ;;
  *)
    echo "usage: $0 demo|test" >&2
    exit 2
    ;;
esac
