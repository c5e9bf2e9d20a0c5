#!/bin/sh
# The multi-threaded suites (ctest label "threaded": daemon, Neato client, BLE, NIR station)
# under ThreadSanitizer, in their own build directory:
#   tools/tsan.sh [BUILD_DIR]        (default build-tsan; JOBS=2 by default)
# Every report fails the run, including those of the robocleand and roboclean processes the
# black-box tests start: they all log to BUILD_DIR/tsan-reports/.
set -eu
cd "$(dirname "$0")/.."
dir="${1:-build-tsan}"
JOBS="${JOBS:-2}"

# A unity build (quicker); roboclean_cli opts out (file-local names repeat there).
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROBOCLEAN_TSAN=ON \
  -DROBOCLEAN_WERROR=ON -DCMAKE_UNITY_BUILD=ON -DROBOCLEAN_BUILD_BENCH=OFF >/dev/null
cmake --build "$dir" -j "$JOBS" --target threaded_tests

reports="$PWD/$dir/tsan-reports"
rm -rf "$reports"
mkdir -p "$reports"
# Code under TSan runs several times slower: the tests' waits stretch to match.
export ROBOCLEAN_TEST_TIMEOUT_SCALE="${ROBOCLEAN_TEST_TIMEOUT_SCALE:-4}"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:log_path=$reports/tsan${TSAN_OPTIONS:+:$TSAN_OPTIONS}"
if [ -f tests/tsan.supp ]; then
  TSAN_OPTIONS="$TSAN_OPTIONS:suppressions=$PWD/tests/tsan.supp"
fi
status=0
ctest --test-dir "$dir" -L threaded -j "$JOBS" --output-on-failure || status=$?
if [ -n "$(ls -A "$reports")" ]; then
  cat "$reports"/*
  echo "tsan.sh: ThreadSanitizer reports above (also in $reports)" >&2
  exit 1
fi
exit "$status"
