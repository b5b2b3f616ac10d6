#!/bin/sh
# ctest cli:allocate — `tiltctl allocate` output and exit codes.
# usage: test_cli_allocate.sh TILTCTL DATA_DIR   (DATA_DIR = tests/data/vehicles)
# The vehicles: mass 1.5 kg, g 9.81, kf 1e-5, omega in [0, 1500] rad/s (22.5 N per rotor),
# km/kf = 0.016 m; fixed_hexa: six fixed rotors on 0.25 m arms; ryll_quad: four rotors tilting
# about their arms within +-0.6 rad (fully actuated).
set -u
. "$(dirname "$0")/cli_test_lib.sh"
have_py=0
command -v python3 >/dev/null 2>&1 && have_py=1
pycheck() {  # pycheck NAME PYTHON-EXPRESSION-ON-d (the JSON in $tmp.out)
  [ $have_py -eq 1 ] || return 0
  check "$1" $(python3 -c 'import json,sys,math; d=json.load(open(sys.argv[1])); assert '"$2" "$tmp.out" 2>/dev/null; echo $?)
}
mg=14.715

# Hover demand on the hexa: every level achieved, m g / 6 on each rotor, exit 0.
"$exe" allocate "$data/fixed_hexa.toml" --wrench 0,0,0,0,0,$mg --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "hexa hover: exit 0" $([ $rc -eq 0 ]; echo $?)
check "one line of JSON" $([ "$(wc -l <"$tmp.out")" -eq 1 ] && grep -q '^{.*}$' "$tmp.out"; echo $?)
pycheck "exactly the documented keys" 'set(d)=={"thrust","tilt","achieved","unallocated","levels","active_limits","iterations"}'
pycheck "levels in the default order, all achieved" '[l["name"] for l in d["levels"]]==["roll_pitch","yaw","vertical_force","lateral_force"] and all(l["achieved"] for l in d["levels"])'
# (The allocator holds each achieved level within 1e-9 of its scale, 135 N for the forces:
# 1e-6 N is well above that and far below any physical effect.)
pycheck "m g / 6 each, no tilt" 'all(abs(f-14.715/6)<1e-6 for f in d["thrust"]) and d["tilt"]==[]'
pycheck "achieved = demand" 'all(abs(a-b)<1e-6 for a,b in zip(d["achieved"],[0,0,0,0,0,14.715]))'

# 97 % of the maximum collective (0.97 * 135 N) with a 0.3 N m roll demand fits: a spread of
# +-0.4 N around 21.8 N. At 105 % (141.75 N) it does not: roll is kept exactly, the collective
# gives way (exit 1: not all of the wrench), every thrust within [0, 22.5] N.
"$exe" allocate "$data/fixed_hexa.toml" --wrench 0.3,0,0,0,0,130.95 --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "hexa 97 % + roll: exit 0" $([ $rc -eq 0 ]; echo $?)
pycheck "97 %: all of it" 'abs(d["achieved"][0]-0.3)<1e-6 and abs(d["achieved"][5]-130.95)<1e-6'
"$exe" allocate "$data/fixed_hexa.toml" --wrench 0.3,0,0,0,0,141.75 --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "hexa 105 % + roll: exit 1" $([ $rc -eq 1 ]; echo $?)
pycheck "roll achieved exactly" 'abs(d["achieved"][0]-0.3)<1e-6 and d["levels"][0]["achieved"] is True'
pycheck "pitch and yaw held at 0" 'abs(d["achieved"][1])<1e-6 and abs(d["achieved"][2])<1e-6 and d["levels"][1]["achieved"] is True'
pycheck "the collective gives way" 'd["levels"][2]["achieved"] is False and 120<d["achieved"][5]<135 and d["unallocated"][5]>6.75'
pycheck "achieved + unallocated = demand" 'all(abs(a+u-w)<1e-9 for a,u,w in zip(d["achieved"],d["unallocated"],[0.3,0,0,0,0,141.75]))'
pycheck "thrusts within [0, 22.5] N" 'all(-1e-9<=f<=22.5+1e-9 for f in d["thrust"])'
pycheck "an upper thrust limit is active" 'any(a["variable"]=="thrust" and a["bound"]=="upper" and a["kind"]=="position" and 1<=a["index"]<=6 for a in d["active_limits"])'

# The Ryll quad makes a lateral force at level attitude by tilting: all achieved.
"$exe" allocate "$data/ryll_quad.toml" --wrench 0,0,0,0,2,$mg --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "ryll lateral force: exit 0" $([ $rc -eq 0 ]; echo $?)
pycheck "ryll: achieved = demand, tilts within 0.6 rad" 'all(abs(a-b)<1e-6 for a,b in zip(d["achieved"],[0,0,0,0,2,14.715])) and len(d["tilt"])==4 and all(abs(q)<=0.6+1e-12 for q in d["tilt"]) and max(abs(q) for q in d["tilt"])>0.01 and d["iterations"]>=1'

# --frame frd: the same hover demand written in FRD (z down); the output in FRD too.
"$exe" allocate "$data/fixed_hexa.toml" --wrench 0,0,0,0,0,-$mg --frame frd --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--frame frd: exit 0" $([ $rc -eq 0 ]; echo $?)
pycheck "frd: achieved Fz = -m g, thrust m g / 6" 'abs(d["achieved"][5]+14.715)<1e-6 and all(abs(f-14.715/6)<1e-6 for f in d["thrust"])'

# Rate limits: the Ryll quad with tilt rate limits of 1 rad/s, from zero tilt, one 0.02 s sample:
# each tilt moves at most 0.02 rad, too little for 2 N of lateral force (about 0.14 rad on two
# rotors): the higher levels are kept, the lateral force is not, and the rate limit is active.
sed 's/^  max = 0.6$/  max = 0.6\n  rate_limit = 1.0/' "$data/ryll_quad.toml" >"$tmp.rate.toml"
"$exe" allocate "$tmp.rate.toml" --wrench 0,0,0,0,2,$mg --tilt 0,0,0,0 --thrust 3.67875,3.67875,3.67875,3.67875 --dt 0.02 --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "rate-limited tilt: exit 1" $([ $rc -eq 1 ]; echo $?)
pycheck "rate-limited tilt: |q| <= 0.02 rad" 'all(abs(q)<=0.02+1e-12 for q in d["tilt"]) and max(abs(q) for q in d["tilt"])>0.019'
pycheck "rate-limited tilt: moments and Fz kept, lateral force not" '[l["achieved"] for l in d["levels"]]==[True,True,True,False] and 0<d["achieved"][4]<2'
pycheck "rate-limited tilt: a tilt rate limit is active" 'any(a["variable"]=="tilt_actuator" and a["kind"]=="rate" for a in d["active_limits"])'
"$exe" allocate "$tmp.rate.toml" --wrench 0,0,0,0,2,$mg --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "the same without --dt: exit 0" $([ $rc -eq 0 ]; echo $?)
rm -f "$tmp.rate.toml"

# Text output.
"$exe" allocate "$data/fixed_hexa.toml" --wrench 0,0,0,0,0,$mg >"$tmp.out" 2>&1; rc=$?
check "text output: exit 0" $([ $rc -eq 0 ] && grep -q '^allocation: whole wrench achieved' "$tmp.out"; echo $?)

# 2: bad input, one line on stderr, nothing on stdout.
bad() {  # bad NAME EXPECTED-TEXT ARGS...
  name=$1; text=$2; shift 2
  "$exe" allocate "$@" >"$tmp.out" 2>"$tmp.err"; rc=$?
  check "$name: exit 2" $([ $rc -eq 2 ]; echo $?)
  check "$name: message" $(grep -qF -- "$text" "$tmp.err"; echo $?)
  check "$name: one line, stdout empty" $([ "$(wc -l <"$tmp.err")" -eq 1 ] && [ ! -s "$tmp.out" ]; echo $?)
}
bad "five wrench entries" '--wrench: expected 6 values (Mx,My,Mz,Fx,Fy,Fz), found 5' "$data/fixed_hexa.toml" --wrench 0,0,0,0,1
bad "a nan in the wrench" '--wrench: entry 2 "nan" is not a finite number [N m, N]' "$data/fixed_hexa.toml" --wrench 0,nan,0,0,0,1
bad "a thrust beyond its range" 'key "rotor[2]": --thrust entry 2 = 30 N is outside' "$data/fixed_hexa.toml" --wrench 0,0,0,0,0,1 --thrust 1,30,1,1,1,1
bad "a tilt count that does not match" '--tilt: expected 4 values' "$data/ryll_quad.toml" --wrench 0,0,0,0,0,1 --tilt 0,0
bad "a tilt beyond its limit" 'key "rotor[3].tilt[1]": --tilt entry 3 = 0.7 rad is outside' "$data/ryll_quad.toml" --wrench 0,0,0,0,0,1 --tilt 0,0,0.7,0
bad "a negative sample time" '--dt -1: the sample time must be in [0, 10] s' "$data/fixed_hexa.toml" --wrench 0,0,0,0,0,1 --dt -1
bad "a missing file" 'no_such.toml' "$data/no_such.toml" --wrench 0,0,0,0,0,1
bad "a malformed vehicle" 'bad_mass.toml:' "$data/bad_mass.toml" --wrench 0,0,0,0,0,1

"$exe" allocate --help >"$tmp.out" 2>&1; rc=$?
check "allocate --help exits 0" $([ $rc -eq 0 ] && grep -q -- '--wrench' "$tmp.out"; echo $?)
exit $fail
