#!/usr/bin/env bash
# Control-step latency: builds the Google Benchmark suites (Release, -O2 -DNDEBUG) into
# build-bench/, runs them pinned to one core, and writes to out/bench/:
#   latency.json  every suite's Google Benchmark JSON, merged (each pass kept)
#   latency.md    the table: median, p99 and max per benchmark (docs/benchmarks.md)
#   horizon.png   the MPC step time against the prediction horizon
#
#   scripts/bench.sh            5 passes of every suite (about 3 minutes of runs here)
#   scripts/bench.sh --quick    1 pass, a smaller MPC sweep, no design-time suite (about 10 s)
#   BUILD=dir OUT=dir JOBS=n    build directory, output directory, compile jobs (default 2)
#
# Pins the runs to core 1 (taskset) when there are two cores or more. Instruction counts:
# scripts/instruction-counts.sh.
set -euo pipefail
cd "$(dirname "$0")/.."

quick=0
case "${1:-}" in
  --quick) quick=1 ;;
  "") ;;
  *) echo "usage: scripts/bench.sh [--quick]" >&2; exit 2 ;;
esac
build=${BUILD:-build-bench}
out=${OUT:-out/bench}

bash scripts/setup.sh
if ! command -v python3 >/dev/null 2>&1; then
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
    --no-install-recommends \
    python3
fi

flags="-O2 -DNDEBUG"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="$flags" \
  -DTILTCTL_BUILD_TESTS=OFF -DTILTCTL_BUILD_EXAMPLES=OFF -DTILTCTL_BUILD_BENCHMARKS=ON >/dev/null
# The default target: every suite and count_steps (no tests, no examples in this build), so
# that the jobs compile several suites at once.
nice -n 10 cmake --build "$build" -j "${JOBS:-2}"
suites=(bm_bench bm_control bm_mpc bm_qp bm_dynamics bm_allocation)
[ $quick -eq 1 ] || suites+=(bm_design)

pin=()
if command -v taskset >/dev/null 2>&1 && [ "$(nproc)" -ge 2 ]; then pin=(taskset -c 1); fi
reps=5
[ $quick -eq 1 ] && reps=1
mkdir -p "$out/raw"
rm -f "$out"/raw/*.json
{
  echo "date:      $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "cpu:       $(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1)," \
       "$(nproc) cores, $(lscpu 2>/dev/null | sed -n 's/^Hypervisor vendor: *//p' | head -1)"
  echo "compiler:  $(c++ --version | head -1)"
  echo "flags:     $flags (Release), project warnings; ${pin[*]:-not pinned}"
  echo "load:      $(cut -d' ' -f1-3 /proc/loadavg) (1, 5, 15 min, before the runs)"
  echo "command:   scripts/bench.sh ${1:-}  ($reps pass(es) per benchmark)"
} >"$out/about.txt"

for s in "${suites[@]}"; do
  args=(--benchmark_repetitions=$reps --benchmark_display_aggregates_only=true
        --benchmark_out="$out/raw/$s.json" --benchmark_out_format=json)
  if [ $quick -eq 1 ]; then
    case $s in
      bm_mpc) args+=("--benchmark_filter=ThesisStep|SweepStep/.*/n:8") ;;
      bm_dynamics) args+=("--benchmark_filter=rotors:[24]/" --benchmark_min_time=0.05) ;;
    esac
  fi
  echo "bench: $s"
  "${pin[@]}" "$build/benchmarks/$s" "${args[@]}" 2>/dev/null >"$out/raw/$s.txt"
done

python3 benchmarks/bench_report.py "$out" "$out"/raw/*.json
gnuplot "$out/horizon.gp"
echo "bench: wrote $out/latency.json, $out/latency.md, $out/horizon.png"
