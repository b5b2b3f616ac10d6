# Shared by the tests/cli/test_cli_*.sh scripts (sourced): arguments, the check helper and a
# temporary-file prefix removed on exit.
#   usage of a script: test_cli_<name>.sh TILTCTL DATA_DIR
exe=$1
data=$2
fail=0
check() {  # check NAME CONDITION-RESULT(0/1)
  if [ "$2" -ne 0 ]; then echo "FAIL: $1"; fail=1; else echo "ok:   $1"; fi
}
tmp=${TMPDIR:-/tmp}/tiltctl_cli_test.$$
trap 'rm -f "$tmp".out "$tmp".err "$tmp".png' EXIT
