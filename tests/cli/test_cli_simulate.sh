#!/bin/sh
# ctest cli:simulate — `tiltctl simulate` and `tiltctl sweep`: metrics, output files, exit codes.
# usage: test_cli_simulate.sh TILTCTL DATA_DIR   (DATA_DIR = tests/cli/data)
set -u
. "$(dirname "$0")/cli_test_lib.sh"
trap 'rm -rf "$tmp".out "$tmp".err "$tmp".png "$tmp".dir' EXIT
have_py=0
command -v python3 >/dev/null 2>&1 && have_py=1
# pycheck NAME PYTHON-EXPRESSION: an assertion on d (the JSON in $tmp.out) and on the variables
# below (csv: the rows of $csv_file as dicts; deg = 180/pi).
csv_file=/dev/null
pycheck() {
  [ $have_py -eq 1 ] || return 0
  check "$1" $(python3 -c '
import csv, json, math, sys
d = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
deg = 180 / math.pi
assert '"$2" "$tmp.out" "$csv_file" 2>/dev/null; echo $?)
}
out=$tmp.dir

# 0: a 2 s run of the §8.5.2 controller: the documented keys, in order, with their types.
"$exe" simulate "$data/sim_short.toml" --json --out "$out" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "sim_short exits 0" $([ $rc -eq 0 ]; echo $?)
check "stderr empty" $([ ! -s "$tmp.err" ]; echo $?)
check "one line of JSON" $([ "$(wc -l <"$tmp.out")" -eq 1 ] && grep -q '^{.*}$' "$tmp.out"; echo $?)
csv_file=$out/sim_short.csv
pycheck "the fixed keys first, in order" 'list(d)[:8]==["experiment","samples","rms_error","settled","tilt_command_range","max_constraint_violation","qp_failures","step_time_us"]'
pycheck "experiment and samples" 'd["experiment"]=="sim_short" and d["samples"]==100 and type(d["samples"]) is int'
pycheck "rms_error: theta1, theta2 >= 0" 'set(d["rms_error"])=={"theta1","theta2"} and all(isinstance(v,float) and v>=0 for v in d["rms_error"].values())'
pycheck "settled is a boolean" 'type(d["settled"]) is bool'
pycheck "tilt_command_range within 0..20 deg" 'len(d["tilt_command_range"])==2 and -1e-9<=d["tilt_command_range"][0]<=d["tilt_command_range"][1]<=0.3491+1e-9'
pycheck "max_constraint_violation >= 0, qp_failures an int" 'd["max_constraint_violation"]>=0 and type(d["qp_failures"]) is int and d["qp_failures"]>=0'
pycheck "step_time_us: 0 < median <= p99 <= max" 'set(d["step_time_us"])=={"median","p99","max"} and 0<d["step_time_us"]["median"]<=d["step_time_us"]["p99"]<=d["step_time_us"]["max"]'
pycheck "not diverged" 'd["diverged"] is False'

# The CSV: a header naming each column with its unit, one row per sample, consistent with the
# JSON (the RMS error recomputed from the rows).
check "CSV written" $([ -s "$csv_file" ]; echo $?)
check "CSV header" $(head -1 "$csv_file" | grep -q '^t_s,theta1_deg,theta2_deg,theta4_deg,theta1_dot_dps,theta2_dot_dps,theta4_dot_dps,theta1_ref_deg,theta2_ref_deg,theta1_meas_deg,theta2_meas_deg,theta4_meas_deg,theta1_dot_meas_dps,theta2_dot_meas_dps,theta4_dot_meas_dps,f1_cmd_N,f2_cmd_N,alpha1_cmd_deg,alpha2_cmd_deg,f1_applied_N,f2_applied_N,alpha1_applied_deg,alpha2_applied_deg,alpha_ef1_deg,alpha_ef2_deg,qp_iterations,fallback,step_time_us$'; echo $?)
check "CSV: 100 samples" $([ "$(wc -l <"$csv_file")" -eq 101 ]; echo $?)
pycheck "CSV: t = k Ts" 'all(abs(float(r["t_s"])-0.02*k)<1e-9 for k,r in enumerate(rows))'
pycheck "CSV: references in deg, theta1 steps at 1 s" 'all(float(r["theta2_ref_deg"])==20 for r in rows) and all(float(r["theta1_ref_deg"])==(10 if float(r["t_s"])>=1-1e-9 else 0) for r in rows)'
pycheck "CSV: RMS of theta1 - ref is the JSON's" 'abs(math.sqrt(sum((float(r["theta1_deg"])-float(r["theta1_ref_deg"]))**2 for r in rows)/len(rows))-d["rms_error"]["theta1"]*deg)<1e-6'
pycheck "CSV: tilt commands span the JSON range" 'abs(min(min(float(r["alpha1_cmd_deg"]),float(r["alpha2_cmd_deg"])) for r in rows)-d["tilt_command_range"][0]*deg)<1e-6 and abs(max(max(float(r["alpha1_cmd_deg"]),float(r["alpha2_cmd_deg"])) for r in rows)-d["tilt_command_range"][1]*deg)<1e-6'
pycheck "CSV: applied tilts within the mechanism, thrusts within the ESC range" 'all(-1e-7<=float(r[c])<=20.0024 for r in rows for c in ("alpha1_applied_deg","alpha2_applied_deg")) and all(0<float(r[c])<2.3 for r in rows for c in ("f1_applied_N","f2_applied_N"))'

# The plots: two non-empty PNGs named after the experiment.
if command -v gnuplot >/dev/null 2>&1; then
  for f in sim_short_states.png sim_short_inputs.png; do
    check "$f written" $([ -s "$out/$f" ] && [ "$(head -c 4 "$out/$f" | tail -c 3)" = "PNG" ]; echo $?)
  done
else
  echo "skip: plots (gnuplot not installed)"
fi

# Text output, in degrees.
"$exe" simulate "$data/sim_short.toml" --out "$out/text" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "text output exits 0" $([ $rc -eq 0 ] && grep -q 'rms \[deg\]' "$tmp.out" && grep -q '^settled:' "$tmp.out" && grep -q 'theta2' "$tmp.out"; echo $?)
check "--out creates nested directories" $([ -s "$out/text/sim_short.csv" ]; echo $?)

# The attitude LQR tracks theta4 only and commands no tilt.
"$exe" simulate "$data/sim_attitude.toml" --json --out "$out" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "sim_attitude exits 0" $([ $rc -eq 0 ]; echo $?)
csv_file=$out/sim_attitude.csv
pycheck "attitude: rms_error has theta4 only, no tilt_command_range" 'set(d["rms_error"])=={"theta4"} and "tilt_command_range" not in d and d["samples"]==50'
pycheck "attitude: theta4 falls from 15 deg, tilts stay 0" 'abs(float(rows[0]["theta4_deg"])-15)<1e-9 and abs(float(rows[-1]["theta4_deg"]))<15 and all(float(r["alpha1_cmd_deg"])==0 and float(r["alpha2_cmd_deg"])==0 for r in rows)'

# Without gnuplot: the CSV is still written, exit 1 with a message.
rm -f "$out/sim_short.csv"
PATH=/nonexistent "$exe" simulate "$data/sim_short.toml" --json --out "$out" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "no gnuplot exits 1" $([ $rc -eq 1 ] && grep -q 'gnuplot not found' "$tmp.err"; echo $?)
check "no gnuplot: CSV still written" $([ -s "$out/sim_short.csv" ]; echo $?)

# 2: bad input, one line naming file, line and key; nothing on stdout.
bad() {  # bad FILE EXPECTED-MESSAGE-PREFIX (after "tiltctl simulate: DATA/")
  "$exe" simulate "$data/$1" --json --out "$out" >"$tmp.out" 2>"$tmp.err"; rc=$?
  check "$1 exits 2" $([ $rc -eq 2 ]; echo $?)
  check "$1 message" $(grep -qF "tiltctl simulate: $data/$2" "$tmp.err"; echo $?)
  check "$1 message is one line, stdout empty" $([ "$(wc -l <"$tmp.err")" -eq 1 ] && [ ! -s "$tmp.out" ]; echo $?)
}
bad sim_bad_unknown_controller.toml 'sim_bad_unknown_controller.toml:10:8: key "controller.type": must be "attitude_lqr"'
bad sim_bad_horizon_zero.toml 'sim_bad_horizon_zero.toml:11:11: key "controller.horizon": value 0 must be in [1, 500]'
bad sim_bad_ts.toml 'sim_bad_ts.toml:4:6: key "experiment.Ts": value -0.02 must be > 0 [s]'
bad sim_bad_missing_parameters.toml 'sim_bad_missing_parameters.toml:6:1: key "plant.parameters": missing'
"$exe" simulate "$data/no_such_file.toml" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "missing file exits 2" $([ $rc -eq 2 ] && grep -q 'no_such_file.toml: cannot open file' "$tmp.err"; echo $?)
"$exe" simulate >"$tmp.out" 2>"$tmp.err"; rc=$?
check "missing argument exits 2" $([ $rc -eq 2 ]; echo $?)

# --help
"$exe" simulate --help >"$tmp.out" 2>&1; rc=$?
check "simulate --help exits 0" $([ $rc -eq 0 ] && grep -q -- '--json' "$tmp.out" && grep -q -- '--out' "$tmp.out"; echo $?)
"$exe" sweep --help >"$tmp.out" 2>&1; rc=$?
check "sweep --help exits 0" $([ $rc -eq 0 ] && grep -q -- '--threads' "$tmp.out"; echo $?)

# sweep: a 1 s smoke run on 2 threads; one JSON object per case, nominal first; CSV and Markdown.
"$exe" sweep "$data/sweep_short.toml" --json --threads 2 --out "$out" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "sweep exits 0" $([ $rc -eq 0 ]; echo $?)
csv_file=$out/sweep_short_sweep.csv
pycheck "sweep: a JSON array, nominal first, every case ran" 'isinstance(d,list) and len(d)>=2 and d[0]["label"]=="nominal" and all(c["status"]=="Ok" and c["samples"]==50 for c in d)'
pycheck "sweep: per-case metrics" 'all(set(c["rms_error"])=={"theta1","theta2"} and type(c["settled"]) is bool and type(c["diverged"]) is bool and "theta1_oscillation" in c and "tilt_command_range" in c for c in d)'
pycheck "sweep: CSV has one row per case, in order" '[r["label"] for r in rows]==[c["label"] for c in d] and all(abs(float(r["rms_theta1_deg"])-c["rms_error"]["theta1"]*deg)<1e-6 for r,c in zip(rows,d))'
check "sweep: Markdown table" $(grep -q '^| nominal |' "$out/sweep_short_sweep.md"; echo $?)
"$exe" sweep "$data/sweep_short.toml" --threads 1 --out "$out" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "sweep text exits 0" $([ $rc -eq 0 ] && grep -q '^nominal ' "$tmp.out" && grep -q 'rms theta1 \[deg\]' "$tmp.out"; echo $?)
"$exe" sweep "$data/sim_bad_ts.toml" --out "$out" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "sweep bad file exits 2" $([ $rc -eq 2 ] && grep -q 'tiltctl sweep: .*sim_bad_ts.toml:4:6: key "experiment.Ts"' "$tmp.err"; echo $?)
"$exe" sweep "$data/sweep_short.toml" --threads 0 >"$tmp.out" 2>"$tmp.err"; rc=$?
check "sweep --threads 0 exits 2" $([ $rc -eq 2 ]; echo $?)

# 1: a loop that leaves the bench's envelope (an inverted pendulum the attitude LQR cannot hold):
# exit 1, "diverged": true, "settled": false, where and when; strict JSON (no NaN/Infinity).
csv_file=$out/sim_diverge.csv
"$exe" simulate "$data/sim_diverge.toml" --json --out "$out" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "divergent loop exits 1" $([ $rc -eq 1 ]; echo $?)
check "divergent loop: one line on stderr naming file, state and envelope" $([ "$(wc -l <"$tmp.err")" -eq 1 ] && grep -q "^tiltctl simulate: $data/sim_diverge.toml: the closed loop diverged: theta4 = .* deg left the bench's envelope \[-90, 90\] deg at t = " "$tmp.err"; echo $?)
[ $have_py -eq 1 ] && check "divergent loop: strict JSON (no NaN or Infinity)" $(python3 -c '
import json, sys
def no(c): raise ValueError(c)
json.load(open(sys.argv[1]), parse_constant=no)' "$tmp.out" 2>/dev/null; echo $?)
pycheck "divergent loop: diverged, not settled, the documented keys kept" 'd["diverged"] is True and d["settled"] is False and list(d)[:8]==["experiment","samples","rms_error","settled","max_constraint_violation","qp_failures","step_time_us","planned_samples"]'
pycheck "divergent loop: theta4 outside +-90 deg, early, before any overflow" 'd["divergence"]["reason"]=="envelope" and d["divergence"]["state"]=="theta4" and math.pi/2<abs(d["divergence"]["value"])<math.pi and d["divergence"]["bounds"]==[-math.pi/2,math.pi/2] and 0<d["samples"]<d["planned_samples"]==100'
pycheck "divergent loop: t is the end of the last sample run" 'abs(d["divergence"]["t"]-0.02*d["samples"])<1e-12'
pycheck "divergent loop: the CSV holds the samples run, all inside the envelope" 'len(rows)==d["samples"] and all(abs(float(r["theta4_deg"]))<=90 for r in rows) and max(abs(float(r["theta4_deg"])) for r in rows)>30'
pycheck "divergent loop: every number finite" 'all(math.isfinite(v) for v in d["rms_error"].values()) and math.isfinite(d["theta1_oscillation"])'
"$exe" simulate "$data/sim_short.toml" --json --out "$out" >"$tmp.out" 2>"$tmp.err"
pycheck "sim_short: divergence null" 'd["divergence"] is None and d["diverged"] is False'
"$exe" simulate "$data/sim_diverge.toml" --out "$out" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "divergent loop, text: exit 1, DIVERGED on the samples line" $([ $rc -eq 1 ] && grep -q "^samples: .* of 100 .*DIVERGED: theta4 = " "$tmp.out"; echo $?)

# The sweep reports its divergent cases one by one (JSON, CSV, Markdown, one stderr line each)
# and exits 1; the parameter-set cases (c > 0 again) stay in the envelope.
csv_file=$out/sim_diverge_sweep.csv
"$exe" sweep "$data/sim_diverge.toml" --json --threads 2 --out "$out" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "sweep with divergent cases exits 1" $([ $rc -eq 1 ]; echo $?)
pycheck "sweep: some cases diverge, some do not; divergence set exactly on those" 'any(c["diverged"] for c in d) and not all(c["diverged"] for c in d) and all((c["divergence"] is not None)==c["diverged"] for c in d) and d[0]["diverged"]'
pycheck "sweep: the parameter-set cases stay in" 'all(not c["diverged"] for c in d if c["label"].startswith("plant: calculated set"))'
pycheck "sweep: CSV divergence column filled exactly for the divergent cases" '[bool(r["divergence"]) for r in rows]==[c["diverged"] for c in d] and all((r["diverged"]=="true")==c["diverged"] for r,c in zip(rows,d))'
[ $have_py -eq 1 ] && check "sweep: one stderr line per divergent case, naming it" $(python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
err = open(sys.argv[2]).read().splitlines()
div = [c["label"] for c in d if c["diverged"]]
assert len(err) == len(div), (len(err), len(div))
for label, line in zip(div, err):
    assert line.startswith("tiltctl sweep: ") and ("case \"%s\" diverged: " % label) in line, line
' "$tmp.out" "$tmp.err" 2>/dev/null; echo $?)
check "sweep: Markdown lists the divergent cases" $(grep -q '^Cases that diverged' "$out/sim_diverge_sweep.md" && grep -q '^- nominal: theta4 = ' "$out/sim_diverge_sweep.md"; echo $?)

# 8: progress on stderr only when it is a terminal (above, redirected: stderr stays empty).
if command -v script >/dev/null 2>&1; then
  script -qec "$exe simulate $data/sim_short.toml --json --out $out" /dev/null >"$tmp.out" 2>&1; rc=$?
  check "on a terminal: progress shown, then the JSON" $([ $rc -eq 0 ] && grep -q 'tiltctl simulate: sim_short: .* % (.* of 100 samples)' "$tmp.out" && grep -q '"experiment": "sim_short"' "$tmp.out"; echo $?)
  script -qec "$exe sweep $data/sweep_short.toml --threads 2 --out $out" /dev/null >"$tmp.out" 2>&1; rc=$?
  check "sweep on a terminal: progress in cases" $([ $rc -eq 0 ] && grep -q 'tiltctl sweep: sweep_short: .* % (.* of .* cases)' "$tmp.out"; echo $?)
else
  echo "skip: progress on a terminal (script not installed)"
fi
"$exe" sweep "$data/sweep_short.toml" --json --threads 2 --out "$out" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "sweep redirected: no progress on stderr" $([ $rc -eq 0 ] && [ ! -s "$tmp.err" ]; echo $?)

# 8: an unknown subcommand is named back, one line, exit 2.
"$exe" frobnicate --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "unknown subcommand: exit 2, named, one line" $([ $rc -eq 2 ] && [ "$(wc -l <"$tmp.err")" -eq 1 ] && grep -q '^tiltctl: unknown subcommand "frobnicate"; give qp, vehicle, allocate, simulate or sweep (see --help)$' "$tmp.err" && [ ! -s "$tmp.out" ]; echo $?)
exit $fail
