#!/usr/bin/env bash
# Builds every libFuzzer target (tests/fuzz/fuzz_<name>.cpp) with clang and runs each one for
# SECONDS (default 60) on a scratch copy of its seed corpus (tests/fuzz/corpus/<name>/; the
# committed corpus never grows). Exits non-zero on any crash, leak, timeout, out-of-memory or
# sanitizer report, after printing one summary line per target.
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]      e.g.  scripts/fuzz.sh 60 fuzz_matrix_io
#
# Environment: FUZZ_CXX (default clang++), FUZZ_BUILD_DIR (default build-fuzz), JOBS (default 2).
# Per target, in $FUZZ_BUILD_DIR/fuzz-work/<target>/: log.txt (libFuzzer's output), corpus/
# (the grown scratch corpus) and artifacts/ (crash-*, leak-*, timeout-*, oom-* inputs; replay
# one with `$FUZZ_BUILD_DIR/tests/fuzz/<target> <file>`). A <target minus fuzz_>.dict next to
# the sources is passed as -dict.
set -euo pipefail

seconds=${1:-60}
[[ $# -gt 0 ]] && shift
if ! [[ $seconds =~ ^[0-9]+$ ]] || [[ $seconds -eq 0 ]]; then
  echo "usage: $0 [SECONDS] [TARGET...]  (SECONDS a positive integer, got '$seconds')" >&2
  exit 2
fi

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${FUZZ_BUILD_DIR:-$root/build-fuzz}
cxx=${FUZZ_CXX:-clang++}
jobs=${JOBS:-2}
fuzz_src=$root/tests/fuzz

if ! command -v "$cxx" >/dev/null 2>&1; then
  echo "fuzz.sh: $cxx not found; libFuzzer needs clang (Debian: apt-get install clang" \
       "libclang-rt-dev)" >&2
  exit 2
fi

# Targets: the arguments, or every tests/fuzz/fuzz_*.cpp.
targets=("$@")
if [[ ${#targets[@]} -eq 0 ]]; then
  for src in "$fuzz_src"/fuzz_*.cpp; do
    [[ -e $src ]] && targets+=("$(basename "$src" .cpp)")
  done
fi
if [[ ${#targets[@]} -eq 0 ]]; then
  echo "fuzz.sh: no tests/fuzz/fuzz_*.cpp found" >&2
  exit 2
fi

# No CMAKE_BUILD_TYPE: the targets bring their own -O1 -g, and asserts stay on.
mkdir -p "$build"
CXX=$cxx cmake -S "$root" -B "$build" -DCMAKE_CXX_COMPILER="$cxx" \
  -DTILTCTL_BUILD_FUZZERS=ON -DTILTCTL_BUILD_TESTS=OFF -DTILTCTL_BUILD_EXAMPLES=OFF \
  -DTILTCTL_BUILD_BENCHMARKS=OFF -DTILTCTL_INSTALL=OFF >"$build/configure.log" 2>&1 || {
  cat "$build/configure.log" >&2
  echo "fuzz.sh: configure failed" >&2
  exit 2
}
build_args=()
for t in "${targets[@]}"; do build_args+=(--target "$t"); done
cmake --build "$build" "${build_args[@]}" -j"$jobs"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
[[ $ASAN_OPTIONS == *detect_leaks=* ]] || ASAN_OPTIONS+=:detect_leaks=1

failed=0
summary=()
for t in "${targets[@]}"; do
  bin=$build/tests/fuzz/$t
  name=${t#fuzz_}
  work=$build/fuzz-work/$t
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts"
  if [[ -d $fuzz_src/corpus/$name ]]; then
    cp -R "$fuzz_src/corpus/$name/." "$work/corpus/"
  else
    echo "fuzz.sh: warning: $t has no seed corpus (tests/fuzz/corpus/$name/)" >&2
  fi
  extra=()
  [[ -f $fuzz_src/$name.dict ]] && extra+=(-dict="$fuzz_src/$name.dict")

  echo "== $t: ${seconds} s (log: $work/log.txt)"
  start=$(date +%s)
  set +e
  "$bin" -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=4096 -timeout=30 \
    -print_final_stats=1 -artifact_prefix="$work/artifacts/" "${extra[@]}" \
    "$work/corpus" >"$work/log.txt" 2>&1
  rc=$?
  set -e
  elapsed=$(( $(date +%s) - start ))

  runs=$(sed -n 's/^stat::number_of_executed_units: *\([0-9]*\).*/\1/p' "$work/log.txt" | tail -1)
  if [[ -z $runs ]]; then  # crashed before the final stats: the last "#N ..." status line
    runs=$(sed -n 's/^#\([0-9][0-9]*\).*/\1/p' "$work/log.txt" | tail -1)
  fi
  result=clean
  if grep -q 'ERROR: LeakSanitizer' "$work/log.txt"; then result="LEAK"
  elif grep -q 'ERROR: AddressSanitizer' "$work/log.txt"; then result="ASAN"
  elif grep -q 'runtime error:' "$work/log.txt"; then result="UBSAN"
  elif grep -q 'ERROR: libFuzzer: timeout' "$work/log.txt"; then result="TIMEOUT"
  elif grep -q 'ERROR: libFuzzer: out-of-memory' "$work/log.txt"; then result="OOM"
  elif grep -q 'ERROR: libFuzzer' "$work/log.txt"; then result="CRASH"
  elif [[ $rc -ne 0 ]]; then result="EXIT $rc"
  fi
  if [[ $result != clean ]]; then
    failed=1
    artifact=$(ls -1 "$work/artifacts" 2>/dev/null | head -1)
    [[ -n $artifact ]] && result+=" (input: $work/artifacts/$artifact)"
    echo "-- $t: last lines of the log:" >&2
    tail -40 "$work/log.txt" >&2
  fi
  summary+=("$(printf '%-28s runs=%-11s seconds=%-5s result=%s' "$t" "${runs:-?}" "$elapsed" "$result")")
done

echo "== fuzz summary"
printf '%s\n' "${summary[@]}"
exit $failed
