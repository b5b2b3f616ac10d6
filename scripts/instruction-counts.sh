#!/usr/bin/env bash
# Instructions per call of the run-time steps of benchmarks/count_steps, natively (x86-64,
# valgrind --tool=callgrind) and for the armhf cross build (qemu-arm's log of every translated
# block and every block executed: -d in_asm,exec,nochain; a block's instruction count times its
# executions). Each step runs twice, with K and 2K calls: the difference cancels the set-up
# (design, the recorded closed loop) and leaves K calls. Prints the table and writes it to
# out/bench/instructions.md.
#
#   scripts/instruction-counts.sh [STEP...]     (default: every step of count_steps --list)
#   K=1000  CPI=2  VFP_CYCLES=20  NATIVE=build-bench  ARMHF=build-armhf  OUT=out/bench
#
# The time figures assume a 1 GHz Cortex-A8 (the BeagleBone's AM335x) and Ts = 20 ms:
#   cycles ≈ instructions × CPI (CPI=2), and a second estimate that charges each VFP/NEON
#   instruction VFP_CYCLES cycles (the Cortex-A8's VFP is not pipelined) and the others one.
set -euo pipefail
cd "$(dirname "$0")/.."
K=${K:-1000}
CPI=${CPI:-2}
VFP_CYCLES=${VFP_CYCLES:-20}
native=${NATIVE:-build-bench}
armhf=${ARMHF:-build-armhf}
out=${OUT:-out/bench}
sysroot=/usr/arm-linux-gnueabihf

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
if ! command -v valgrind >/dev/null 2>&1; then
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
    --no-install-recommends \
    valgrind
fi
if [ ! -x "$native/benchmarks/count_steps" ]; then
  cmake -S . -B "$native" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O2 -DNDEBUG" \
    -DTILTCTL_BUILD_TESTS=OFF -DTILTCTL_BUILD_EXAMPLES=OFF -DTILTCTL_BUILD_BENCHMARKS=ON >/dev/null
  nice -n 10 cmake --build "$native" -j "${JOBS:-2}" --target count_steps
fi
if [ ! -x "$armhf/benchmarks/count_steps" ]; then
  bash scripts/cross-build.sh "$armhf" count_steps
fi
native_bin=$native/benchmarks/count_steps
arm_bin=$armhf/benchmarks/count_steps

steps=("$@")
[ ${#steps[@]} -gt 0 ] || mapfile -t steps < <("$native_bin" --list)

# x86-64: instructions executed (callgrind's "Collected" Ir) by one run.
native_count() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$native_bin" "$1" "$2" 2>&1 |
    sed -n 's/^==[0-9]*== Collected : \([0-9]*\)$/\1/p'
}
# armhf: "total vfp" instructions executed by one run under qemu-arm. in_asm lists each
# translated block ("IN:" then one "0xADDR:  code  mnemonic ..." line per instruction); exec
# logs "Trace N: HOST [.../PC/...]" for every block executed (nochain: every execution).
arm_count() {
  qemu-arm -L "$sysroot" -d in_asm,exec,nochain "$arm_bin" "$1" "$2" 2>&1 >/dev/null |
    awk '
      /^IN:/ { inblock = 1; first = ""; next }
      inblock && /^0x[0-9a-f]+:/ {
        addr = tolower(substr($1, 3, length($1) - 3))
        sub(/^0+/, "", addr)
        if (first == "") { first = addr; n[first] = 0; v[first] = 0 }
        n[first]++
        # the mnemonic: the first field after the code (one or two groups of hex digits)
        for (i = 2; i <= NF; i++)
          if (!((length($i) == 4 || length($i) == 8) && $i ~ /^[0-9a-f]+$/)) break
        if ($i ~ /^v/) v[first]++
        next
      }
      inblock && !/^0x/ { inblock = 0 }
      /^Trace / {
        split($0, f, "/")
        addr = tolower(f[2]); sub(/^0+/, "", addr)
        total += n[addr]; vfp += v[addr]
        if (!(addr in n)) missing++
      }
      END { printf "%d %d %d\n", total, vfp, missing }'
}

mkdir -p "$out"
table=$out/instructions.md
{
  echo "| step | x86-64 instr / call | armhf instr / call | armhf VFP/NEON instr / call |" \
       "% of Ts at CPI $CPI | % of Ts, VFP at $VFP_CYCLES cycles |"
  echo "|---|---|---|---|---|---|"
} >"$table"
# count(2K) - count(K), i.e. K calls: x86-64, armhf and armhf VFP/NEON instructions.
per_call() {
  local n1 n2 a1 a2 v1 v2 m1 m2
  n1=$(native_count "$1" "$K")
  n2=$(native_count "$1" $((2 * K)))
  read -r a1 v1 m1 < <(arm_count "$1" "$K")
  read -r a2 v2 m2 < <(arm_count "$1" $((2 * K)))
  [ "$m1" -eq 0 ] && [ "$m2" -eq 0 ] ||
    echo "warning: $1: $m1/$m2 executed blocks not in the log" >&2
  echo "$(((n2 - n1))) $(((a2 - a1))) $(((v2 - v1)))"
}
for s in "${steps[@]}"; do
  case $s in *_copy_*) continue ;; esac  # subtracted from its *_step_* below
  read -r dn da dv < <(per_call "$s")
  copy=${s/_step_/_copy_}
  if [ "$copy" != "$s" ] && "$native_bin" --list | grep -qx "$copy"; then
    read -r cn ca cv < <(per_call "$copy")
    dn=$((dn - cn)) da=$((da - ca)) dv=$((dv - cv))
  fi
  awk -v s="$s" -v K="$K" -v dn="$dn" -v da="$da" -v dv="$dv" -v cpi="$CPI" -v vc="$VFP_CYCLES" '
  BEGIN {
    x = dn / K; a = da / K; v = dv / K
    ts_cycles = 0.020 * 1e9
    printf "| %s | %.0f | %.0f | %.0f | %.3f %% | %.3f %% |\n", s, x, a, v,
      100 * a * cpi / ts_cycles, 100 * ((a - v) + v * vc) / ts_cycles }' | tee -a "$table"
done
echo "instruction-counts: K = $K and $((2 * K)) calls; wrote $table" >&2
