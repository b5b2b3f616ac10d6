#!/bin/sh
# ctest cli:trbc_bench — the firmware binary on the simulated bench: configuration errors exit 2
# naming file, line and key; the self-test passes; a short run writes the CSV log; SIGINT to a
# --realtime run leaves the outputs safe and keeps the log; a second instance on the same lock
# file is refused; start-up checks: a log that cannot be written and gain files that do not
# stabilise their design model exit 2 before anything runs (--force runs the gains).
# usage: test_trbc_bench.sh TRBC_BENCH CONFIG_DIR   (CONFIG_DIR = examples/bench_firmware/config)
set -u
. "$(dirname "$0")/cli_test_lib.sh"
tmp=${TMPDIR:-/tmp}/trbc_bench_test.$$
lock=$tmp.pid
trap 'rm -f "$tmp".out "$tmp".err "$tmp".csv "$tmp".toml "$tmp".pid "$tmp".out2 "$tmp".err2 "$tmp".K.txt "$tmp".csv.force' EXIT
cfg=$data/sim_attitude_lqr.toml
run() { "$exe" --lock "$lock" "$@"; }

# 1. Configuration errors: exit 2, one line `file:line:col: key "...": ...` on stderr.
bad_config() {  # bad_config NAME SED-SCRIPT EXPECTED-REGEX
  sed "$2" "$cfg" >"$tmp.toml"
  run --config "$tmp.toml" --backend sim >"$tmp.out" 2>"$tmp.err"; rc=$?
  check "$1: exit 2" $([ $rc -eq 2 ]; echo $?)
  check "$1: one located line" $([ "$(wc -l <"$tmp.err")" -eq 1 ] && grep -Eq "^trbc-bench: $tmp.toml:$3" "$tmp.err"; echo $?)
  [ $rc -eq 2 ] || cat "$tmp.err"
}
bad_config "unknown key" 's/^sched_priority = 0 .*/sched_prio = 0/' \
  '[0-9]+:1: key "run.sched_prio": unknown key'
bad_config "ESC pulse out of range" 's/^\[run\]/[esc]\nmax_pulse_us = 2500\n[run]/' \
  '[0-9]+:16: key "esc.max_pulse_us": value 2500 must be in \[900, 2100\]'
bad_config "ESC min >= max" 's/^\[run\]/[esc]\nmin_pulse_us = 1700\nmax_pulse_us = 1200\n[run]/' \
  '[0-9]+:16: key "esc.max_pulse_us": min_pulse_us = 1700 is not below max_pulse_us = 1200'
ts_line=$(grep -n '^Ts = ' "$cfg" | cut -d: -f1)
bad_config "Ts <= 0" 's/^Ts = 0.02/Ts = 0.0/' "$ts_line:6: key \"experiment.Ts\": value 0 must be > 0"
bad_config "Ts < 0" 's/^Ts = 0.02/Ts = -0.02/' "$ts_line:6: key \"experiment.Ts\": value -0.02 must be > 0"
run --config "$data/no_such.toml" --backend sim >"$tmp.out" 2>"$tmp.err"; rc=$?
check "missing file: exit 2" $([ $rc -eq 2 ] && grep -q "no_such.toml" "$tmp.err"; echo $?)
run --config "$cfg" --backend wifi >"$tmp.out" 2>"$tmp.err"; rc=$?
check "bad --backend: exit 2" $([ $rc -eq 2 ] && grep -q "give linux, fake:DIR or sim" "$tmp.err"; echo $?)
run --backend sim >"$tmp.out" 2>"$tmp.err"; rc=$?
check "no --config: exit 2" $([ $rc -eq 2 ]; echo $?)

# 2. Dry run (no device) and self-test on the simulated bench.
run --config "$data/bench_sec8_5_2.toml" --dry-run >"$tmp.out" 2>"$tmp.err"; rc=$?
check "dry run of the bench config: exit 0" $([ $rc -eq 0 ] && grep -q "^dry run: configuration and controller OK" "$tmp.out"; echo $?)
run --config "$cfg" --backend sim --self-test >"$tmp.out" 2>"$tmp.err"; rc=$?
check "self-test on sim passes" $([ $rc -eq 0 ] && grep -q "^self-test passed (sim backend)" "$tmp.out" && ! grep -q FAIL "$tmp.out"; echo $?)

# 3. A short simulated run writes the CSV log (header with units, one row per sample).
run --config "$data/sim_sec8_5_2.toml" --backend sim --duration 1 --log "$tmp.csv" --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "short sim run: exit 0" $([ $rc -eq 0 ] && grep -q '"reason":"completed"' "$tmp.out"; echo $?)
check "short sim run: no deadline misses, outputs safe" $(grep -q '"deadline_misses":0,' "$tmp.out" && grep -q '"outputs_safe":true' "$tmp.out"; echo $?)
check "CSV header names units" $(head -1 "$tmp.csv" | grep -q '^k,t_s,theta1_deg,theta2_deg,theta4_deg,theta1_dot_dps,theta2_dot_dps,theta4_dot_dps,theta1_ref_deg,theta2_ref_deg,accel_theta4_deg,gyro_dps,f1_cmd_N,f2_cmd_N,alpha1_cmd_deg,alpha2_cmd_deg,esc1_us,esc2_us,servo1_us,servo2_us,clamped,qp_iterations,fallback,sensor_faults,compute_us,latency_us$'; echo $?)
check "CSV: 50 samples" $([ "$(wc -l <"$tmp.csv")" -eq 51 ]; echo $?)
check "lock released after the run" $([ ! -s "$lock" ]; echo $?)

# 3b. Start-up checks. A log that cannot be opened (a path under a regular file fails even for
#    root): exit 2 with one line naming it, before the lock, the backend or any output; also in
#    a dry run. Nothing ran, so nothing was reported on stdout.
for mode in "--backend sim --json" "--dry-run"; do
  run --config "$cfg" $mode --log /dev/null/x.csv >"$tmp.out" 2>"$tmp.err"; rc=$?
  check "unwritable log ($mode): exit 2 at start-up" $([ $rc -eq 2 ] && [ ! -s "$tmp.out" ]; echo $?)
  check "unwritable log ($mode): one line naming the path" $([ "$(wc -l <"$tmp.err")" -eq 1 ] && grep -q '^trbc-bench: log /dev/null/x.csv: cannot open for writing (Not a directory); give a writable --log or run.log_file$' "$tmp.err"; echo $?)
done
check "unwritable log: the lock was not taken" $([ ! -s "$lock" ]; echo $?)
# Gains loaded from files that destabilise the design model: K = [[-5, 0], [5, 0]] makes the
# thrust torque L (f1 - f2) = +120 theta4 [1/s^2], more than the disbalance c = 37 [1/s^2]
# pulls back: positive feedback. Exit 2 naming the radius and the file, unless --force.
printf '%s\n' '-5 0' '5 0' >"$tmp.K.txt"
{ cat "$cfg"; printf '[gains]\nattitude_K = "%s"\n' "$tmp.K.txt"; } >"$tmp.toml"
for mode in "--backend sim --duration 1" "--dry-run"; do
  run --config "$tmp.toml" $mode --log "$tmp.csv.force" >"$tmp.out" 2>"$tmp.err"; rc=$?
  check "destabilising gains ($mode): exit 2, nothing run" $([ $rc -eq 2 ] && [ ! -s "$tmp.out" ] && [ ! -e "$tmp.csv.force" ]; echo $?)
  check "destabilising gains ($mode): one line naming the file and the radius" $([ "$(wc -l <"$tmp.err")" -eq 1 ] && grep -Eq "^trbc-bench: gains $tmp.K.txt: the attitude loop closed on the design model has spectral radius 1\.[0-9]+ >= 1 .*refused \(--force runs them anyway\)$" "$tmp.err"; echo $?)
done
run --config "$tmp.toml" --dry-run --force >"$tmp.out" 2>"$tmp.err"; rc=$?
check "destabilising gains, --force dry run: exit 0, warned, the plan says NOT STABLE" $([ $rc -eq 0 ] && grep -q '^trbc-bench: warning: gains .*running them (--force)$' "$tmp.err" && grep -q '^gains attitude loop: spectral radius 1\..* (NOT STABLE)$' "$tmp.out"; echo $?)
run --config "$tmp.toml" --backend sim --duration 1 --force --json --log "$tmp.csv.force" >"$tmp.out" 2>"$tmp.err"; rc=$?
rows=$(sed -n 's/.*"log_rows":\([0-9]*\).*/\1/p' "$tmp.out")
check "destabilising gains, --force: it runs (RUN reached, log written), with the warning" $([ $rc -ne 2 ] && grep -q 'warning: gains .*running them (--force)' "$tmp.err" && [ -n "$rows" ] && [ "$rows" -gt 0 ] && [ -s "$tmp.csv.force" ]; echo $?)
check "destabilising gains, --force: outputs safe at the end" $(grep -q '"outputs_safe":true' "$tmp.out"; echo $?)
# Without gain files there is nothing to check (the designed gains are stable by the DARE).
run --config "$cfg" --dry-run >"$tmp.out" 2>"$tmp.err"; rc=$?
check "dry run without gain files: exit 0, no gain check line" $([ $rc -eq 0 ] && ! grep -q '^gains ' "$tmp.out"; echo $?)

# 4. A --realtime run holds the lock: a second instance is refused naming the holder; SIGINT
#    then stops the first with its outputs safe and its log kept.
"$exe" --lock "$lock" --config "$cfg" --backend sim --realtime --duration 20 --log "$tmp.csv" --json >"$tmp.out" 2>"$tmp.err" &
pid=$!
i=0
while [ ! -s "$lock" ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
run --config "$cfg" --backend sim --duration 1 --log "$tmp.csv.2" >"$tmp.out2" 2>"$tmp.err2"; rc=$?
check "second instance refused" $([ $rc -eq 1 ] && grep -q "lock file $lock is held by process $pid" "$tmp.err2"; echo $?)
check "second instance wrote no log" $([ ! -e "$tmp.csv.2" ]; echo $?)
sleep 3.5  # arm 0.2 s, trim 0.2 s, warm-up 2 s: then about 1 s into RUN
kill -INT $pid
wait $pid; rc=$?
check "SIGINT: exit 1 (stopped)" $([ $rc -eq 1 ] && grep -q '"reason":"stop request"' "$tmp.out" && grep -q '"stop_signal":"SIGINT"' "$tmp.out"; echo $?)
check "SIGINT: outputs safe (idle, neutral, disabled)" $(grep -q '"outputs_safe":true' "$tmp.out" && grep -q '"esc_duty_ns":\[1000000,1000000\],"servo_duty_ns":\[1500000,1500000\],"enabled":false' "$tmp.out"; echo $?)
rows=$(sed -n 's/.*"log_rows":\([0-9]*\).*/\1/p' "$tmp.out")
check "SIGINT: the log up to the stop is kept" $([ -n "$rows" ] && [ "$rows" -gt 10 ] && [ "$rows" -lt 1000 ] && [ "$(wc -l <"$tmp.csv")" -eq $((rows + 1)) ]; echo $?)
[ $fail -eq 0 ] || { cat "$tmp.out" "$tmp.err"; }
rm -f "$tmp.csv.2"
exit $fail
