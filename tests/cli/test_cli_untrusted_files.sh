#!/bin/sh
# ctest cli:untrusted_files — every reader refuses files it must not read, quickly: /dev/zero, a
# FIFO without a writer and a sparse file above the size cap each exit 2 within 1 s, with one
# line naming the file and saying why, for `tiltctl vehicle`, `tiltctl qp`, `tiltctl simulate`,
# `trbc-bench --config`, and a configuration whose [gains] file is one of them.
# usage: test_cli_untrusted_files.sh TILTCTL TRBC_BENCH CONFIG_DIR
#        (CONFIG_DIR = examples/bench_firmware/config)
set -u
tiltctl=$1
bench=$2
config_dir=$3
fail=0
check() {  # check NAME CONDITION-RESULT(0/1)
  if [ "$2" -ne 0 ]; then echo "FAIL: $1"; fail=1; else echo "ok:   $1"; fi
}
dir=$(mktemp -d "${TMPDIR:-/tmp}/tiltctl_untrusted.XXXXXX") || exit 1
trap 'rm -rf "$dir"' EXIT

fifo=$dir/fifo.toml
mkfifo "$fifo" || { echo "FAIL: mkfifo"; exit 1; }
big=$dir/big.toml
truncate -s 3G "$big" || { echo "FAIL: truncate"; exit 1; }   # sparse: no disk used

now_ms() { echo $(( $(date +%s%N) / 1000000 )); }

# refused NAME EXPECTED-MESSAGE-REGEX COMMAND...: exit 2 within 1 s (timeout 5 stops a hang),
# one line on stderr matching the regex.
refused() {
  name=$1
  want=$2
  shift 2
  t0=$(now_ms)
  timeout 5 "$@" >"$dir/out" 2>"$dir/err" </dev/null
  rc=$?
  ms=$(( $(now_ms) - t0 ))
  echo "      $name: exit $rc after $ms ms"
  check "$name: exit 2" $([ $rc -eq 2 ]; echo $?)
  check "$name: within 1 s" $([ $ms -lt 1000 ]; echo $?)
  check "$name: one line naming the file and why" \
    $([ "$(wc -l <"$dir/err")" -eq 1 ] && grep -Eq "$want" "$dir/err"; echo $?)
  [ $rc -eq 2 ] || head -c 300 "$dir/err"
}

for reader in vehicle qp simulate; do
  refused "tiltctl $reader /dev/zero" '/dev/zero: not a regular file \(a character device\)' \
    "$tiltctl" "$reader" /dev/zero
  refused "tiltctl $reader FIFO" "$fifo: not a regular file \\(a FIFO\\)" \
    "$tiltctl" "$reader" "$fifo"
  refused "tiltctl $reader directory" "$dir: not a regular file \\(a directory\\)" \
    "$tiltctl" "$reader" "$dir"
done
refused "tiltctl vehicle 3 GiB" "$big: 3 GiB is above the 1 MiB cap for vehicle files" \
  "$tiltctl" vehicle "$big"
refused "tiltctl qp 3 GiB" "$big: 3 GiB is above the 64 MiB cap for QP files" \
  "$tiltctl" qp "$big"
refused "tiltctl simulate 3 GiB" "$big: 3 GiB is above the 1 MiB cap for experiment files" \
  "$tiltctl" simulate "$big" --out "$dir/sim"

# (timeout runs programs, not shell functions: the options are spelled out each time)
refused "trbc-bench --config /dev/zero" '/dev/zero: not a regular file \(a character device\)' \
  "$bench" --lock "$dir/pid" --backend sim --dry-run --config /dev/zero
refused "trbc-bench --config FIFO" "$fifo: not a regular file \\(a FIFO\\)" \
  "$bench" --lock "$dir/pid" --backend sim --dry-run --config "$fifo"
refused "trbc-bench --config 3 GiB" \
  "$big: 3 GiB is above the 1 MiB cap for configuration files" \
  "$bench" --lock "$dir/pid" --backend sim --dry-run --config "$big"

# A valid configuration (it passes --dry-run) whose [gains] attitude_K is the bad file; the
# message names the key, then the gain file and why.
cfg=$config_dir/sim_attitude_lqr.toml
timeout 5 "$bench" --lock "$dir/pid" --backend sim --dry-run --config "$cfg" >"$dir/out" 2>"$dir/err"
check "the base configuration passes --dry-run" $?
for gain in /dev/zero "$fifo" "$big"; do
  { cat "$cfg"; printf '\n[gains]\nattitude_K = "%s"\n' "$gain"; } >"$dir/gains.toml"
  case $gain in
    /dev/zero) why='not a regular file \(a character device\)' ;;
    "$fifo") why='not a regular file \(a FIFO\)' ;;
    *) why='3 GiB is above the 64 MiB cap for matrix files' ;;
  esac
  refused "trbc-bench [gains] attitude_K = $gain" \
    "gains.toml:[0-9]+:[0-9]+: key \"gains.attitude_K\": $gain: $why" \
    "$bench" --lock "$dir/pid" --backend sim --dry-run --config "$dir/gains.toml"
done

exit $fail
