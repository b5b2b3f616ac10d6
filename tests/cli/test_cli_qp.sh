#!/bin/sh
# ctest cli:qp — `tiltctl qp` output and exit codes.  usage: test_cli_qp.sh TILTCTL DATA_DIR
set -u
. "$(dirname "$0")/cli_test_lib.sh"

# 0: solved. One JSON object with the API.md keys; x = (0.5, 0.5), objective 1/4 - 1 + 1 = 0.25.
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

# --help
"$exe" qp --help >"$tmp.out" 2>&1; rc=$?
check "qp --help exits 0" $([ $rc -eq 0 ] && grep -q -- '--json' "$tmp.out"; echo $?)
"$exe" --help >"$tmp.out" 2>&1; rc=$?
check "--help exits 0" $([ $rc -eq 0 ] && grep -q 'qp' "$tmp.out"; echo $?)
exit $fail
