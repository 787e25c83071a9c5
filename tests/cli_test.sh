#!/usr/bin/env bash
# Command-line behaviour as a user sees it: exit codes, one-line errors, outputs on disk.
# Usage: cli_test.sh LANDSCAPE_BINARY OUTPUT_DIR
set -u
bin="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
fail=0; passed=0
check() {  # check NAME CONDITION...
  local name="$1"; shift
  if "$@"; then passed=$((passed + 1)); else echo "FAILED: $name"; fail=$((fail + 1)); fi
}

# A run at 1 and 2 threads writes bit-identical signature files.
"$bin" run sweep_chair -o "$out/t1" --threads 1 -q > /dev/null 2> "$out/err"
check "run exits 0" test $? -eq 0
"$bin" run sweep_chair -o "$out/t2" --threads 2 -q --no-visuals > /dev/null 2>> "$out/err"
check "signature identical at 1 and 2 threads" cmp -s "$out/t1/signature.sig" "$out/t2/signature.sig"
check "json identical at 1 and 2 threads" cmp -s "$out/t1/signature.sig.json" "$out/t2/signature.sig.json"
for f in signature.svg object.vtk sensors.vtk trajectories.vtk fields.vdb sensor_index.vdb run.json; do
  check "run writes $f" test -s "$out/t1/$f"
done
check "--no-visuals writes no VTK" test ! -e "$out/t2/trajectories.vtk"

d=$("$bin" compare "$out/t1/signature.sig" "$out/t2/signature.sig.json")
check "compare of identical signatures prints 0" test "$d" = "0"
"$bin" run sweep_chair -o "$out/s7" --seed 7 -q --no-visuals > /dev/null
d=$("$bin" compare "$out/t1/signature.sig" "$out/s7/signature.sig")
check "another seed gives a positive distance" awk -v d="$d" 'BEGIN { exit !(d > 0) }'
"$bin" info "$out/s7/signature.sig" | grep -q "seed            7"
check "info shows the seed" test $? -eq 0

# Bad input: non-zero exit and one line on stderr naming the problem.
expect_error() {  # expect_error NAME PATTERN ARGS...
  local name="$1" pattern="$2"; shift 2
  "$bin" "$@" > /dev/null 2> "$out/err"
  local rc=$?
  check "$name exits non-zero" test $rc -ne 0
  check "$name says '$pattern'" grep -q -- "$pattern" "$out/err"
  check "$name prints one line" test "$(wc -l < "$out/err")" -eq 1
}
expect_error "missing scene" "no such scene file" run "$out/nope.json" -o "$out/x"
printf '{"object": {"mesh": "builtin:chair"}, "drivers": [{"type": "rigid", "mesh": "builtin:box", "keyframes": [{"time_seconds": 0, "scale": 2}]}]}' > "$out/typo.json"
expect_error "unknown key" "/drivers/0/keyframes/0/scale: unknown key" run "$out/typo.json" -o "$out/x"
printf '{"object": {"mesh": "missing.obj"}, "drivers": [{"type": "rigid", "mesh": "builtin:box", "keyframes": [{"time_seconds": 0}]}]}' > "$out/nomesh.json"
expect_error "missing mesh" "missing.obj: no such file" run "$out/nomesh.json" -o "$out/x"
scenes_dir="$(dirname "$0")/../scenes/library"
sed 's/"bins": 16/"bins": 8/' "$scenes_dir/sweep_chair.json" > "$out/bins8.json"
"$bin" run "$out/bins8.json" -o "$out/bins8" -q --no-visuals > /dev/null
expect_error "incomparable signatures" "bins differs" compare "$out/t1/signature.sig" "$out/bins8/signature.sig"
expect_error "bad weights" "--weights" compare "$out/t1/signature.sig" "$out/t1/signature.sig" --weights speed=2
expect_error "garbage signature" "not valid JSON" info "$out/err"

echo "$passed passed, $fail failed"
test $fail -eq 0
