#!/bin/sh
# ctest cli:qp — `tiltctl qp` output and exit codes.  usage: test_cli_qp.sh TILTCTL DATA_DIR
set -u
. "$(dirname "$0")/cli_test_lib.sh"

# 0: solved. One JSON object with the keys of docs/qp-files.md; x = (0.5, 0.5), objective 1/4 - 1 + 1 = 0.25.
"$exe" qp "$data/small.qp" --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "small.qp exits 0" $([ $rc -eq 0 ]; echo $?)
check "one line of JSON" $([ "$(wc -l <"$tmp.out")" -eq 1 ] && grep -q '^{.*}$' "$tmp.out"; echo $?)
check "status Ok" $(grep -q '"status": "Ok"' "$tmp.out"; echo $?)
check "objective incl. c0" $(grep -Eq '"objective": 0\.2(5|49999999999999|500000000000000)[0-9]*,' "$tmp.out"; echo $?)
check "iterations" $(grep -Eq '"iterations": [0-9]+,' "$tmp.out"; echo $?)
check "x" $(grep -Eq '"x": \[0\.(5|49999999999999)[0-9]*, 0\.(5|49999999999999)[0-9]*\]' "$tmp.out"; echo $?)
check "solve_time_us" $(grep -Eq '"solve_time_us": [0-9.e+-]+\}$' "$tmp.out"; echo $?)
if command -v python3 >/dev/null 2>&1; then
  check "valid JSON" $(python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert set(d)=={"status","objective","iterations","x","solve_time_us"}' "$tmp.out"; echo $?)
fi
"$exe" qp "$data/small.qp" >"$tmp.out" 2>&1; rc=$?
check "text output exits 0" $([ $rc -eq 0 ] && grep -q 'status: *Ok' "$tmp.out"; echo $?)

# 1: solver failures.
"$exe" qp "$data/infeasible.qp" --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "infeasible exits 1" $([ $rc -eq 1 ]; echo $?)
check "status Infeasible" $(grep -q '"status": "Infeasible"' "$tmp.out"; echo $?)
"$exe" qp "$data/nonconvex.qp" --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "nonconvex exits 1" $([ $rc -eq 1 ] && grep -q '"status": "NonConvex"' "$tmp.out"; echo $?)

# 2: bad input, one line naming file, line and field.
"$exe" qp "$data/bad_number.qp" --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "bad number exits 2" $([ $rc -eq 2 ]; echo $?)
check "message names file:line:col and section" $(grep -q 'bad_number.qp:6:3: section "f": expected a number, found "zero"' "$tmp.err"; echo $?)
check "message is one line" $([ "$(wc -l <"$tmp.err")" -eq 1 ]; echo $?)
check "nothing on stdout" $([ ! -s "$tmp.out" ]; echo $?)
"$exe" qp "$data/no_such_file.qp" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "missing file exits 2" $([ $rc -eq 2 ] && grep -q 'no_such_file.qp: cannot open file' "$tmp.err"; echo $?)
"$exe" qp >"$tmp.out" 2>"$tmp.err"; rc=$?
check "missing argument exits 2" $([ $rc -eq 2 ] && [ "$(wc -l <"$tmp.err")" -eq 1 ]; echo $?)
"$exe" qp "$data/small.qp" --bogus >"$tmp.out" 2>"$tmp.err"; rc=$?
check "unknown option exits 2" $([ $rc -eq 2 ]; echo $?)

# Standard QPS (Maros-Meszaros form), told apart by content: HS21 with a .qps and a .qp name.
repo_data=$data/../../data
for f in "$repo_data/io/qps/HS21.qps" "$data/hs21_standard.qp"; do
  "$exe" qp "$f" --json >"$tmp.out" 2>"$tmp.err"; rc=$?
  check "standard QPS $(basename "$f") exits 0" $([ $rc -eq 0 ] && grep -q '"status": "Ok"' "$tmp.out"; echo $?)
  check "standard QPS $(basename "$f") objective -99.96 (incl. c0)" $(grep -Eq '"objective": -99\.9(6|59999999999)[0-9]*,' "$tmp.out"; echo $?)
  check "standard QPS $(basename "$f") x = (2, 0)" $(grep -Eq '"x": \[2, (-?0|-?[0-9.]+e-1[0-9])\]' "$tmp.out"; echo $?)
done
"$exe" qp "$repo_data/io/qps/BNDRNG.qps" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "integer columns: exit 0 and a note on stderr" $([ $rc -eq 0 ] && grep -q 'note: 2 integer columns read as continuous' "$tmp.err"; echo $?)
"$exe" qp "$data/bad_column.qps" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "bad standard QPS exits 2" $([ $rc -eq 2 ]; echo $?)
check "bad standard QPS names line, column, section, field" $(grep -q 'bad_column.qps:7:10: section "COLUMNS": row name: unknown row "c2" (not in ROWS)' "$tmp.err"; echo $?)
"$exe" qp "$data/not_a_qp.txt" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "neither format exits 2" $([ $rc -eq 2 ] && grep -q 'not_a_qp.txt:2: not a QP file' "$tmp.err"; echo $?)

# A .qps sequence: per-QP statistics; exit 1 when any QP is not Ok.
"$exe" qp "$repo_data/qp_sequences/mpc18x6.qps" --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "sequence exits 0" $([ $rc -eq 0 ]; echo $?)
check "sequence: 500 problems, all Ok" $(grep -q '^{"problems": 500, "status": {"Ok": 500}, "iterations": {"min": ' "$tmp.out"; echo $?)
check "sequence: solve time median, p99, max" $(grep -Eq '"solve_time_us": \{"median": [0-9.e+-]+, "p99": [0-9.e+-]+, "max": [0-9.e+-]+\}\}$' "$tmp.out"; echo $?)
if command -v python3 >/dev/null 2>&1; then
  check "sequence JSON: valid, ordered statistics" $(python3 -c '
import json,sys
d=json.load(open(sys.argv[1]))
assert set(d)=={"problems","status","iterations","solve_time_us"}
i=d["iterations"]; t=d["solve_time_us"]
assert 0 <= i["min"] <= i["mean"] <= i["max"] and i["min"] == int(i["min"])
assert 0 < t["median"] <= t["p99"] <= t["max"]' "$tmp.out"; echo $?)
fi
"$exe" qp "$data/seq_mixed.qps" --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "sequence with an infeasible QP exits 1" $([ $rc -eq 1 ]; echo $?)
check "sequence status counts" $(grep -q '"problems": 2, "status": {"Infeasible": 1, "Ok": 1}' "$tmp.out"; echo $?)
"$exe" qp "$data/seq_mixed.qps" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "sequence text output" $([ $rc -eq 1 ] && grep -q '^problems: *2 (n = 2, m = 1)' "$tmp.out" && grep -q '^status: *Infeasible 1' "$tmp.out"; echo $?)
sed 's/^3$/x/' "$data/seq_mixed.qps" >"$tmp.png"  # (the trap removes $tmp.png)
"$exe" qp "$tmp.png" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "bad sequence exits 2, names line and section" $([ $rc -eq 2 ] && grep -q ':29:1: section "lbA": expected a number, found "x"' "$tmp.err"; echo $?)

# --help
"$exe" qp --help >"$tmp.out" 2>&1; rc=$?
check "qp --help exits 0" $([ $rc -eq 0 ] && grep -q -- '--json' "$tmp.out"; echo $?)
"$exe" --help >"$tmp.out" 2>&1; rc=$?
check "--help exits 0" $([ $rc -eq 0 ] && grep -q 'qp' "$tmp.out"; echo $?)
exit $fail
