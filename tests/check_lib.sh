# Sourced by the shell tests (cli_test.sh and the others): `check NAME CONDITION...` counts
# a passed or failed check and names the failures; `finish` prints the count and returns
# the status ctest sees.
fail=0; passed=0
check() {  # check NAME CONDITION...
  local name="$1"; shift
  if "$@"; then passed=$((passed + 1)); else echo "FAILED: $name"; fail=$((fail + 1)); fi
}
finish() {
  echo "$passed passed, $fail failed"
  [ "$fail" -eq 0 ]
}
