#!/bin/sh
# Runs the MPC sweep of bm_mpc and plots the step latency against the prediction horizon
# (docs/img/mpc_cost.png; the table of docs/benchmarks.md, section MPC, comes from the same run).
#   benchmarks/plot_mpc.sh BUILD_DIR [OUT.png]
# Needs gnuplot (Debian: gnuplot-nox). Pins the benchmark to core 1 when taskset exists.
set -eu
build=${1:?usage: plot_mpc.sh BUILD_DIR [OUT.png]}
out=${2:-docs/img/mpc_cost.png}
data=$(mktemp)
trap 'rm -f "$data" "$data.csv"' EXIT
pin=""
command -v taskset >/dev/null 2>&1 && pin="taskset -c 1"
# Five passes; the counters of the plot are their medians (rows ..._median).
$pin "$build/benchmarks/bm_mpc" --benchmark_filter=BM_Mpc_Sweep --benchmark_format=csv \
  --benchmark_repetitions=5 --benchmark_report_aggregates_only=true 2>/dev/null >"$data.csv"
# name "BM_Mpc_Sweep/Nx/Nu/n/iterations:1_median", counters by header name ->
# "Nx Nu n median p99 max"
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) { gsub(/"/, "", $i); col[$i] = i }; next }
         /BM_Mpc_Sweep.*_median/ { gsub(/"/, "", $1); split($1, a, "/");
           print a[2], a[3], a[4], $col["median_us"], $col["p99_us"], $col["max_us"] }' \
  "$data.csv" >"$data"
cat "$data"
mkdir -p "$(dirname "$out")"
# One file per series (n states, control horizon Nu), rows sorted by Nx.
awk -v base="$data" '{ f = base "." $3 "_" $2; print $1, $4, $5, $6 > f }' "$data"
gnuplot <<GP
set terminal pngcairo size 900,560 noenhanced font ",11"
set output "$out"
set title "tiltctl MPC step, warm start, preview reference (median of 5 passes of 200 steps)"
set xlabel "prediction horizon Nx"
set ylabel "step time [us]"
set logscale y
set key outside right
set grid
plot for [i=1:4] sprintf("$data.8_%s", word("2 5 10 20", i)) using 1:2 with linespoints lw 2 \
       lc i title sprintf("n=8, Nu=%s median", word("2 5 10 20", i)), \
     for [i=1:4] sprintf("$data.8_%s", word("2 5 10 20", i)) using 1:3 with linespoints dt 2 \
       lc i title sprintf("n=8, Nu=%s p99", word("2 5 10 20", i)), \
     "$data.12_20" using 1:2 with linespoints lw 2 lc rgb "black" title "n=12, Nu=20 median", \
     "$data.4_2" using 1:2 with linespoints lw 2 lc rgb "gray" title "n=4, Nu=2 median"
GP
rm -f "$data".*_*
echo "wrote $out"
