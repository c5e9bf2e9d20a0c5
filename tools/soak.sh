#!/bin/sh
# The long runs behind docs/reliability.md, on a build that has the tests (default: build):
#   tools/soak.sh [BUILD_DIR]
# CI runs a slice of each (ctest); this runs the whole set and prints the figures:
#   - the fault soak in virtual time (ROBOCLEAN_SOAK_RUNS, default here 1000 runs),
#   - the Neato client against `roboclean sim serve` with 10 % faults (50 seeded runs),
#   - kill -9 of the real robocleand under a stream of tasks (ROBOCLEAN_KILL_ROUNDS, 50).
set -eu
cd "$(dirname "$0")/.."
BUILD="${1:-build}"
RUNS="${ROBOCLEAN_SOAK_RUNS:-1000}"
NEATO_RUNS="${ROBOCLEAN_NEATO_SOAK_RUNS:-50}"
KILLS="${ROBOCLEAN_KILL_ROUNDS:-50}"
cmake --build "$BUILD" -j "${JOBS:-2}" --target contract_net_test neato_soak_test \
  robocleand_crash_test robocleand roboclean >/dev/null
ROBOCLEAN_SOAK_RUNS="$RUNS" "$BUILD/tests/contract_net_test" --gtest_filter='FaultSoak*' |
  grep -E 'fault soak|OK|FAILED'
ROBOCLEAN_SOAK_RUNS="$NEATO_RUNS" "$BUILD/tests/neato_soak_test" | grep -E 'neato soak|requests|commands|unclear|wrong|OK|FAILED'
ROBOCLEAN_KILL_ROUNDS="$KILLS" "$BUILD/tests/robocleand_crash_test" | grep -E 'crash recovery|OK|FAILED'
