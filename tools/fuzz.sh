#!/usr/bin/env bash
# The libFuzzer targets of tests/fuzz/ under ASan and UBSan, in build-fuzz/.
#   tools/fuzz.sh ci              build, then run each target over its seed corpus and regression
#                                 inputs and on for a fixed count of inputs from a fixed seed
#                                 (FUZZ_RUNS, default 20000; FUZZ_SEED, default 1): the same
#                                 inputs on every run, so CI never fails by chance; fails on any
#                                 crash
#   tools/fuzz.sh long [seconds]  random exploration for a time (default 600 s per target)
#   tools/fuzz.sh build           build only
# Both runs print the executions per target. New inputs go to build-fuzz/fuzz-corpus/<target>/,
# crashers to build-fuzz/fuzz-artifacts/<target>/: copy a fixed one to
# tests/fuzz/regressions/<target>/ so that ctest (fuzz_<target>_inputs) keeps it fixed.
set -euo pipefail
cd "$(dirname "$0")/.."

mode="${1:-ci}"
case "$mode" in
  ci) budget=(-seed="${FUZZ_SEED:-1}" -runs="${FUZZ_RUNS:-20000}") ;;
  long) budget=(-max_total_time="${2:-600}") ;;
  build) budget=() ;;
  *) echo "usage: tools/fuzz.sh ci | long [seconds] | build" >&2; exit 2 ;;
esac

# libstdc++ 12's std::expected needs clang 16 or later (clang 14, Debian's default, cannot
# compile it); prefer 19, which needs no workaround (cmake/fuzz.cmake).
pick_clang() {
  for v in 19 18 17 16; do
    if command -v "clang++-$v" >/dev/null &&
       [ -d "/usr/lib/llvm-$v/lib/clang" ] &&
       compgen -G "/usr/lib/llvm-$v/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a" >/dev/null; then
      echo "clang++-$v"
      return 0
    fi
  done
  return 1
}
if ! cxx="$(pick_clang)"; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "fuzz: installing clang-19 and its libFuzzer runtime" >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      clang-19 libclang-rt-19-dev >/dev/null
  fi
  cxx="$(pick_clang)" || { echo "fuzz: needs clang-19 and libclang-rt-19-dev" >&2; exit 1; }
fi

build=build-fuzz
export CMAKE_CXX_COMPILER_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER:-$(command -v ccache || true)}"
# The libraries are compiled once more, with clang: a unity build at -O1 with line tables only
# (enough for the sanitizers' stack traces), so that CI time goes to fuzzing, not compiling.
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -gline-tables-only" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_UNITY_BUILD=ON -DROBOCLEAN_FUZZ=ON \
  -DROBOCLEAN_BUILD_TESTS=OFF -DROBOCLEAN_BUILD_BENCH=OFF >/dev/null
nice -n 10 cmake --build "$build" -j"${FUZZ_JOBS:-2}" --target fuzz_targets
[ "$mode" = build ] && exit 0

targets=$(sed -n 's/^roboclean_fuzz_target(\([a-z_]*\) .*/\1/p' tests/fuzz/CMakeLists.txt)
summary=$(mktemp)
failed=0
for t in $targets; do
  work="$build/fuzz-corpus/$t"
  artifacts="$build/fuzz-artifacts/$t"
  log="$build/fuzz-logs/$t.log"
  # CI starts from the committed inputs only, so that each run fuzzes the same inputs.
  [ "$mode" = ci ] && rm -rf "$work"
  mkdir -p "$work" "$artifacts" "$(dirname "$log")"
  status=ok
  # The first directory receives the new inputs; seeds and regressions stay as committed.
  if ! "$build/tests/fuzz/${t}_fuzz" "${budget[@]}" -print_final_stats=1 \
      -timeout=10 -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="$artifacts/" \
      "$work" "tests/fuzz/corpus/$t" "tests/fuzz/regressions/$t" >"$log" 2>&1; then
    status=CRASH
    failed=1
  fi
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  printf '%-16s %12s %8s  %s\n' "$t" "${execs:-?}" "$status" \
    "$( [ "$status" = ok ] || echo "$log" )" >>"$summary"
done
printf '%-16s %12s %8s\n' target executions result
cat "$summary"
rm -f "$summary"
if [ "$failed" != 0 ]; then
  echo "fuzz: crashes; inputs in $build/fuzz-artifacts/, logs in $build/fuzz-logs/" >&2
  exit 1
fi
echo "fuzz: $(echo "$targets" | wc -w) targets (${budget[*]}), no crash"
