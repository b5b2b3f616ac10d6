#!/bin/sh
# ctest cli:vehicle — `tiltctl vehicle` output and exit codes.
# usage: test_cli_vehicle.sh TILTCTL DATA_DIR   (DATA_DIR = tests/data/vehicles)
set -u
. "$(dirname "$0")/cli_test_lib.sh"
have_py=0
command -v python3 >/dev/null 2>&1 && have_py=1
# pycheck NAME PYTHON-EXPRESSION-ON-d: evaluates an assertion on the JSON in $tmp.out
pycheck() {
  [ $have_py -eq 1 ] || return 0
  check "$1" $(python3 -c 'import json,sys,math; d=json.load(open(sys.argv[1])); assert '"$2" "$tmp.out" 2>/dev/null; echo $?)
}

# 0: the dual-axis quad (X layout, mass 1.5 kg, g 9.81): one JSON object with the documented keys,
# hover thrust m g / 4 on each rotor, level; thrust and tilt together span all 6 directions.
"$exe" vehicle "$data/dual_axis_quad.toml" --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "dual_axis_quad exits 0" $([ $rc -eq 0 ]; echo $?)
check "one line of JSON" $([ "$(wc -l <"$tmp.out")" -eq 1 ] && grep -q '^{.*}$' "$tmp.out"; echo $?)
check "rotors" $(grep -q '"rotors": 4,' "$tmp.out"; echo $?)
check "wrench_order" $(grep -q '"wrench_order": \["Mx", "My", "Mz", "Fx", "Fy", "Fz"\]' "$tmp.out"; echo $?)
pycheck "exactly the documented keys" 'set(d)=={"rotors","wrench_order","effectiveness","rank","hover"} and set(d["hover"])=={"feasible","thrust","tilt","roll","pitch"}'
pycheck "effectiveness is 6 x 4" 'len(d["effectiveness"])==6 and all(len(r)==4 for r in d["effectiveness"])'
pycheck "hover thrust m g / 4 each" 'all(abs(f-1.5*9.81/4)<1e-9 for f in d["hover"]["thrust"])'
pycheck "hover level, feasible, 8 tilt values" 'd["hover"]["feasible"] is True and d["hover"]["roll"]==0 and d["hover"]["pitch"]==0 and len(d["hover"]["tilt"])==8'
pycheck "rank 6" 'd["rank"]==6'
# Column 1 at zero tilt: rotor at L (cos 45, sin 45, 0), L = 0.25, sigma = +1, km/kf = 0.016.
pycheck "effectiveness column 1" 'all(abs(d["effectiveness"][k][0]-v)<1e-12 for k,v in enumerate([0.25*math.sqrt(0.5),-0.25*math.sqrt(0.5),-0.016,0,0,1]))'

# Fixed hexa: rank 4, thrust m g / 6; the quad with tilts at zero: Fz row all ones.
"$exe" vehicle "$data/fixed_hexa.toml" --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "fixed_hexa exits 0" $([ $rc -eq 0 ]; echo $?)
pycheck "hexa rank 4, thrust m g / 6" 'd["rank"]==4 and all(abs(f-1.5*9.81/6)<1e-9 for f in d["hover"]["thrust"]) and d["hover"]["tilt"]==[]'

# Tri-copter: no level trim; the tail tilts and the vehicle rolls.
"$exe" vehicle "$data/tail_tilt_tricopter.toml" --json >"$tmp.out" 2>"$tmp.err"; rc=$?
check "tricopter exits 0" $([ $rc -eq 0 ]; echo $?)
pycheck "tricopter rolls, tail tilts" 'd["hover"]["roll"]!=0 and abs(d["hover"]["tilt"][0])>0.01 and d["rank"]==4'
roll_flu=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["hover"]["roll"])' "$tmp.out" 2>/dev/null)

# --frame frd: y and z rows change sign, roll stays.
"$exe" vehicle "$data/tail_tilt_tricopter.toml" --json --frame frd >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--frame frd exits 0" $([ $rc -eq 0 ]; echo $?)
pycheck "frd: Fz row is -1" 'd["effectiveness"][5]==[-1,-1,-1]'
[ -n "$roll_flu" ] && pycheck "frd: same roll" "abs(d['hover']['roll']-($roll_flu))<1e-15"

# --tilt: the Ryll quad with all beta = 0.1: Fz = cos 0.1 per newton.
"$exe" vehicle "$data/ryll_quad.toml" --json --tilt 0.1,0.1,0.1,0.1 >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--tilt exits 0" $([ $rc -eq 0 ]; echo $?)
pycheck "--tilt changes the effectiveness" 'all(abs(x-math.cos(0.1))<1e-12 for x in d["effectiveness"][5])'

# Text output.
"$exe" vehicle "$data/thesis_bicopter.toml" >"$tmp.out" 2>&1; rc=$?
check "text output exits 0" $([ $rc -eq 0 ] && grep -q 'rank:' "$tmp.out" && grep -q 'hover:' "$tmp.out"; echo $?)

# 2: bad input, one line naming file, line and key; nothing on stdout.
bad() {  # bad FILE EXPECTED-MESSAGE-PREFIX (after "tiltctl vehicle: DATA/")
  "$exe" vehicle "$data/$1" --json >"$tmp.out" 2>"$tmp.err"; rc=$?
  check "$1 exits 2" $([ $rc -eq 2 ]; echo $?)
  check "$1 message" $(grep -qF "tiltctl vehicle: $data/$2" "$tmp.err"; echo $?)
  check "$1 message is one line, stdout empty" $([ "$(wc -l <"$tmp.err")" -eq 1 ] && [ ! -s "$tmp.out" ]; echo $?)
}
bad bad_missing_mass.toml 'bad_missing_mass.toml:2:1: key "vehicle.mass": missing'
bad bad_mass.toml 'bad_mass.toml:3:8: key "vehicle.mass": mass = -1.5 kg is outside [0.001, 10000] kg'
bad bad_inertia.toml 'bad_inertia.toml:4:11: key "vehicle.inertia": inertia J is not positive definite'
bad bad_axis.toml 'bad_axis.toml:12:10: key "rotor[1].tilt[1].axis": has zero length'
bad bad_limits.toml 'bad_limits.toml:13:9: key "rotor[1].tilt[1].min": min = 0.6 > max = -0.6'
bad bad_unknown_key.toml 'bad_unknown_key.toml:14:3: key "rotor[1].tilt[1].maxx": unknown key'
bad bad_type.toml 'bad_type.toml:9:6: key "rotor[1].kf": expected a number, found a string'
bad bad_length.toml 'bad_length.toml:17:12: key "rotor[2].position": expected an array of 3 numbers'
bad bad_frame.toml 'bad_frame.toml:4:9: key "vehicle.frame": must be "flu"'
bad bad_no_rotors.toml 'bad_no_rotors.toml:2:1: key "rotor": no [[rotor]] tables'
bad bad_syntax.toml 'bad_syntax.toml:18:8: TOML syntax error'
bad bad_spin.toml 'bad_spin.toml:18:8: key "rotor[2].spin": value 2'
"$exe" vehicle "$data/no_such_file.toml" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "missing file exits 2" $([ $rc -eq 2 ] && grep -q 'no_such_file.toml: cannot open file' "$tmp.err"; echo $?)
"$exe" vehicle "$data/ryll_quad.toml" --tilt 0.1,0.2 >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--tilt wrong count exits 2" $([ $rc -eq 2 ] && grep -q 'ryll_quad.toml: --tilt: expected 4 values' "$tmp.err"; echo $?)
"$exe" vehicle "$data/ryll_quad.toml" --tilt 0,0,0,0.9 >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--tilt beyond a limit exits 2" $([ $rc -eq 2 ] && grep -q 'key "rotor\[4\].tilt\[1\]": --tilt entry 4 = 0.9 rad is outside' "$tmp.err"; echo $?)
"$exe" vehicle "$data/ryll_quad.toml" --tilt 0,x,0,0 >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--tilt not a number exits 2" $([ $rc -eq 2 ] && grep -q -- '--tilt: entry 2 "x" is not a finite number' "$tmp.err"; echo $?)
"$exe" vehicle "$data/ryll_quad.toml" --frame ned >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--frame ned exits 2" $([ $rc -eq 2 ] && [ "$(wc -l <"$tmp.err")" -eq 1 ]; echo $?)
"$exe" vehicle >"$tmp.out" 2>"$tmp.err"; rc=$?
check "missing argument exits 2" $([ $rc -eq 2 ]; echo $?)

# --plot: a non-empty PNG when gnuplot is there, a clear failure (exit 1) when it is not.
if command -v gnuplot >/dev/null 2>&1; then
  "$exe" vehicle "$data/dual_axis_quad.toml" --tilt 0.3,0,0.3,0,0.3,0,0.3,0 --plot "$tmp.png" >"$tmp.out" 2>"$tmp.err"; rc=$?
  check "--plot exits 0" $([ $rc -eq 0 ]; echo $?)
  check "--plot writes a PNG" $([ -s "$tmp.png" ] && [ "$(head -c 4 "$tmp.png" | tail -c 3)" = "PNG" ]; echo $?)
else
  echo "skip: --plot (gnuplot not installed)"
fi
PATH=/nonexistent "$exe" vehicle "$data/dual_axis_quad.toml" --plot "$tmp.png" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--plot without gnuplot exits 1" $([ $rc -eq 1 ] && grep -q 'gnuplot not found' "$tmp.err"; echo $?)

# Files are untrusted. A name with a line break would end gnuplot's title string and run the
# next line (system(...)): it is refused (exit 2), nothing runs, nothing is plotted.
dir=$(mktemp -d "${TMPDIR:-/tmp}/tiltctl_vehicle_test.XXXXXX")
exe_abs=$(cd "$(dirname "$exe")" && pwd)/$(basename "$exe")  # the plots run inside $dir
body=$(sed -n '/^mass/,$p' "$data/dual_axis_quad.toml")
cat >"$dir/inject.toml" <<'EOF'
[vehicle]
name = "quad'\nsystem(\"touch MARKER\")\n#"
EOF
echo "$body" >>"$dir/inject.toml"
(cd "$dir" && "$exe_abs" vehicle inject.toml --plot inject.png >"$tmp.out" 2>"$tmp.err"); rc=$?
check "a name with a line break exits 2" $([ $rc -eq 2 ]; echo $?)
check "... naming the key and the rule" $(grep -qF 'inject.toml:2:8: key "vehicle.name": has a line break (\x0a) at byte 6; give one line of printable text' "$tmp.err"; echo $?)
check "... and runs nothing" $([ ! -e "$dir/MARKER" ] && [ ! -e "$dir/inject.png" ]; echo $?)
# The same name without the line breaks is one line of text: it plots, and runs nothing (the
# quote in it is doubled for gnuplot).
sed 's/\\n/ /g' "$dir/inject.toml" >"$dir/quoted.toml"
check "the one-line name still holds system(...)" $(grep -qF 'name = "quad'"'"' system(\"touch MARKER\") #"' "$dir/quoted.toml"; echo $?)
if command -v gnuplot >/dev/null 2>&1; then
  (cd "$dir" && "$exe_abs" vehicle quoted.toml --plot quoted.png >"$tmp.out" 2>"$tmp.err"); rc=$?
  check "a name with quotes plots (exit 0)" $([ $rc -eq 0 ] && [ -s "$dir/quoted.png" ]; echo $?)
  check "... and runs nothing" $([ ! -e "$dir/MARKER" ]; echo $?)
fi
# Control characters from a file never reach the terminal raw: an ESC in a name is refused and
# escaped in the message; an ESC, a BEL and a CR in a (quoted) key are escaped in "unknown key".
raw_control=$(printf '[\001-\010\013-\037\177]')
printf '[vehicle]\nname = "red\\u001b[31mtext"\n%s\n' "$body" >"$dir/esc_name.toml"
"$exe" vehicle "$dir/esc_name.toml" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "an ESC in the name exits 2" $([ $rc -eq 2 ] && grep -qF 'key "vehicle.name": has a control character (\x1b) at byte 4' "$tmp.err"; echo $?)
check "... the message has no raw control character" $(! LC_ALL=C grep -q "$raw_control" "$tmp.err"; echo $?)
printf '[vehicle]\n"\\u001b]0;pwned\\u0007\\r" = 1\n%s\n' "$body" >"$dir/esc_key.toml"
"$exe" vehicle "$dir/esc_key.toml" >"$tmp.out" 2>"$tmp.err"; rc=$?
check "an ESC/BEL/CR key exits 2, escaped" $([ $rc -eq 2 ] && grep -qF 'key "vehicle.\x1b]0;pwned\x07\x0d": unknown key' "$tmp.err"; echo $?)
check "... the message has no raw control character" $(! LC_ALL=C grep -q "$raw_control" "$tmp.err"; echo $?)
check "... and is one line" $([ "$(wc -l <"$tmp.err")" -eq 1 ]; echo $?)
rm -rf "$dir"

# --attitude: the Ryll quad (tilts within +-0.6 rad) hovers in place at roll 15 deg (0.2618 rad):
# feasible, the thrust balances m g (sum f cos >= m g), the tilts inside their limits; at roll
# 0.9 rad it would need more tilt than 0.6 rad: exit 1, a reason naming the limit.
"$exe" vehicle "$data/ryll_quad.toml" --json --attitude 0.2618,0,0 >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--attitude 15 deg: ryll exits 0" $([ $rc -eq 0 ]; echo $?)
pycheck "--attitude: feasible at the commanded roll, tilts inside, no reason" 'd["hover"]["feasible"] is True and abs(d["hover"]["roll"]-0.2618)<1e-12 and d["hover"]["pitch"]==0 and all(abs(q)<=0.6 for q in d["hover"]["tilt"]) and max(abs(q) for q in d["hover"]["tilt"])>0.1 and "reason" not in d["hover"] and sum(d["hover"]["thrust"])>=1.5*9.81'
"$exe" vehicle "$data/ryll_quad.toml" --json --attitude 0.9,0,0 >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--attitude beyond authority: exit 1" $([ $rc -eq 1 ]; echo $?)
pycheck "... not feasible, the reason names the tilt limit" 'd["hover"]["feasible"] is False and "tilt" in d["hover"]["reason"] and "0.6" in d["hover"]["reason"]'
# The fixed-tilt hexa (rotors canted +-30 deg about their arms, rank 6) hovers in place at
# roll 15 deg; at 25 deg a rotor would need negative thrust: exit 1, the reason says which.
"$exe" vehicle "$data/canted_hexa.toml" --json --attitude 0.2618,0,0 >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--attitude 15 deg: canted hexa exits 0" $([ $rc -eq 0 ]; echo $?)
pycheck "... feasible, rank 6, no tilt, thrusts positive" 'd["rank"]==6 and d["hover"]["feasible"] is True and d["hover"]["tilt"]==[] and min(d["hover"]["thrust"])>0 and abs(d["hover"]["roll"]-0.2618)<1e-12'
"$exe" vehicle "$data/canted_hexa.toml" --json --attitude 0.4363,0,0 >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--attitude 25 deg: canted hexa exits 1" $([ $rc -eq 1 ]; echo $?)
pycheck "... the reason names the thrust limit" 'd["hover"]["feasible"] is False and "thrust of rotor" in d["hover"]["reason"] and "below its minimum" in d["hover"]["reason"]'
# The flat hexa is underactuated: level hover holds, a roll cannot be held in place.
"$exe" vehicle "$data/fixed_hexa.toml" --json --attitude 0,0,0.5 >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--attitude level (any yaw): hexa exits 0" $([ $rc -eq 0 ]; echo $?)
"$exe" vehicle "$data/fixed_hexa.toml" --json --attitude 0.2,0,0 >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--attitude roll on the flat hexa: exit 1" $([ $rc -eq 1 ]; echo $?)
pycheck "... underactuated, says the attitude it needs" 'd["hover"]["feasible"] is False and "underactuated" in d["hover"]["reason"] and abs(d["hover"]["roll"])<1e-9'
# FRD: pitch changes sign; the Ryll quad at pitch 0.2 rad FLU is pitch -0.2 rad FRD.
"$exe" vehicle "$data/ryll_quad.toml" --json --attitude 0,-0.2,0 --frame frd >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--attitude --frame frd exits 0" $([ $rc -eq 0 ]; echo $?)
pycheck "... the pitch reported in FRD" 'abs(d["hover"]["pitch"]+0.2)<1e-12 and d["hover"]["feasible"] is True'
"$exe" vehicle "$data/ryll_quad.toml" --json --attitude 0.1,0 >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--attitude with two values: exit 2" $([ $rc -eq 2 ] && grep -qF -- '--attitude: expected 3 values (roll,pitch,yaw), found 2' "$tmp.err" && [ ! -s "$tmp.out" ]; echo $?)
"$exe" vehicle "$data/ryll_quad.toml" --json --attitude 0.1,inf,0 >"$tmp.out" 2>"$tmp.err"; rc=$?
check "--attitude inf: exit 2" $([ $rc -eq 2 ] && grep -qF -- '--attitude: entry 2 "inf" is not a finite number [rad]' "$tmp.err"; echo $?)

# --help
"$exe" vehicle --help >"$tmp.out" 2>&1; rc=$?
check "vehicle --help exits 0" $([ $rc -eq 0 ] && grep -q -- '--tilt' "$tmp.out" && grep -q -- '--plot' "$tmp.out"; echo $?)
exit $fail
