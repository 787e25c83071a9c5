#!/usr/bin/env bash
# Command-line behaviour as a user sees it: exit codes, one-line errors, outputs on disk.
# Usage: cli_test.sh LANDSCAPE_BINARY OUTPUT_DIR
set -u
bin="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
source "$(dirname "$0")/check_lib.sh"

# A run at 1 and 2 threads writes bit-identical signature files.
"$bin" run sweep_chair -o "$out/t1" --threads 1 -q > /dev/null 2> "$out/err"
check "run exits 0" test $? -eq 0
"$bin" run sweep_chair -o "$out/t2" --threads 2 -q --no-visuals > /dev/null 2>> "$out/err"
check "signature identical at 1 and 2 threads" cmp -s "$out/t1/signature.sig" "$out/t2/signature.sig"
check "json identical at 1 and 2 threads" cmp -s "$out/t1/signature.sig.json" "$out/t2/signature.sig.json"
for f in signature.svg preview.png object.vtk sensors.vtk trajectories.vtk fields.vdb sensor_index.vdb run.json; do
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
expect_error "garbage signature" "not a signature (no binary signature header, no JSON object)" info "$out/err"
expect_error "a scene given to info" "a scene, not a signature" info "$scenes_dir/pour_cup.json"
expect_error "a dataset spec given to run" "a dataset spec, not a scene" run "$scenes_dir/../datasets/seating.json" --dry-run

expect_error "negative seed" "--seed: must be an integer from 0 to 18446744073709551615, got '-1'" run sweep_chair -o "$out/x" --seed -1
expect_error "zero threads" "--threads" run sweep_chair -o "$out/x" --threads 0
"$bin" run sweep_chair -o "$out/x" --seed abc > /dev/null 2>&1
check "usage errors exit 2" test $? -eq 2
expect_error "saliency of a missing scene" "no such scene file" saliency "$out/nope.json" -o "$out/x"

# Saliency: a PLY whose vertices carry the saliency, as vertex property `saliency` next to
# its viridis RGB (docs/saliency.md).
"$bin" saliency sweep_chair -o "$out/sal" -q --no-visuals > /dev/null 2> "$out/err"
check "saliency exits 0" test $? -eq 0
check "saliency writes saliency.ply" test -s "$out/sal/saliency.ply"
check "saliency writes saliency.vtk" test -s "$out/sal/saliency.vtk"
ply_vertex_has() {  # ply_vertex_has FILE PROPERTY: the header's vertex element lists it
  head -c 4096 "$1" | tr -d '\r' | awk -v p="$2" '/^element vertex/ { v = 1; next }
    /^element/ { v = 0 } v && $1 == "property" && $NF == p { f = 1 } /^end_header/ { exit !f }'
}
check "saliency.ply has a vertex property for the saliency" ply_vertex_has "$out/sal/saliency.ply" saliency
check "saliency.ply has vertex colours" ply_vertex_has "$out/sal/saliency.ply" red

# Correspondence of the sweep on two chairs (the library one and another seed of the family).
sed 's/"builtin:chair"/"builtin:chair?seed=2"/' "$scenes_dir/sweep_chair.json" > "$out/chair2.json"
"$bin" correspond sweep_chair "$out/chair2.json" -o "$out/cor" -q > /dev/null 2> "$out/err"
check "correspond exits 0" test $? -eq 0
for f in a_saliency.ply b_saliency.ply a_regions.ply b_regions.ply regions.csv; do
  check "correspond writes $f" test -s "$out/cor/$f"
done
expect_error "correspond with a bad grid" "grid" correspond sweep_chair "$out/chair2.json" -o "$out/x" --grid 0

# transfer: onto A's own object it is the identity (no shift, A's signature); onto another
# chair the seat height follows B as the rig's own placement does; a cup cannot be sat on
# and is a failed row, not a failed command.
"$bin" transfer sit_chair builtin:chair 'builtin:chair?seed=2' builtin:cup -o "$out/transfer" -q > "$out/transfer.txt" 2> "$out/err"
check "transfer exits 0 while one object fails" test $? -eq 0
t="$out/transfer/transfer.csv"
check "transfer onto A's own object: no shift, distance 0" awk -F, '$1 == "builtin:chair" { found = 1; if ($2 != 0 || $3 != 0 || $4 != 0 || $9 != 0) bad = 1 } END { exit !(found && !bad) }' "$t"
check "transfer onto another chair: the height of its seat" awk -F, '$1 == "builtin:chair?seed=2" { d = $4 - $7; exit !($4 < -0.01 && d * d < 1e-6) }' "$t"
check "transfer: the cup's row names why" grep -q '^builtin:cup,.*seat_height_metres' "$t"
check "transfer writes the transferred run's preview" test -s "$out/transfer/01_chair_seed_2/transferred/preview.png"
check "transfer.md shows it" grep -q "01_chair_seed_2/transferred/preview.png" "$out/transfer/transfer.md"
expect_error "transfer of a wind tunnel" "a wind tunnel cannot be moved" transfer wind_car builtin:car -o "$out/x"

# A dataset whose objects are fitted to a half-size cup: walls of 0.01 m under a fluid of
# 2r = 0.02 m. Each item says so on stderr, in its item.json and on the report page.
"$bin" dataset --scene "$(dirname "$0")/data/scenes/thin_pour.json" --objects builtin:cup --objects 'builtin:cup_handle?seed=1' -o "$out/thin_ds" -q > /dev/null 2> "$out/thin_err"
check "a thin-walled dataset runs" test $? -eq 0
check "each thin-walled item is warned about" test "$(grep -c "warning: .*thinner than the fluid particles' diameter" "$out/thin_err")" -eq 2
check "item.json keeps the warning" grep -q '"warnings"' "$out/thin_ds/items/00000_cup/item.json"
"$bin" report "$out/thin_ds" -q > /dev/null 2>&1
check "the report page shows it" grep -q 'class="warning">warning: .*thinner than' "$out/thin_ds/report.html"

# A tiny dataset on the sweep_chair template (two chairs share a label, so retrieval has
# queries), then the analysis commands on it. --objects takes one value per flag.
objects=(--objects builtin:box --objects 'builtin:chair?seed=1' --objects 'builtin:chair?seed=2')
"$bin" dataset --scene sweep_chair "${objects[@]}" -o "$out/ds" -q > /dev/null 2> "$out/err"
check "dataset exits 0" test $? -eq 0
check "dataset writes index.jsonl" test "$(grep -c '"status":"done"' "$out/ds/index.jsonl")" -eq 3
check "dataset writes dataset.json" test -s "$out/ds/dataset.json"
# --stability on the finished folder: nothing reruns into it, two items rerun beside it.
"$bin" dataset --scene sweep_chair "${objects[@]}" -o "$out/ds" -q --stability 2 > "$out/stab.txt" 2> "$out/err"
check "stability prints its figure" grep -q "^stability: 2 items re-run with another seed" "$out/stab.txt"
check "stability.json has two items and a positive figure" /usr/bin/python3 -c "
import json, sys; j = json.load(open(sys.argv[1])); sys.exit(not (len(j['items']) == 2 and 0 < j['figure'] < 10))" "$out/ds/stability.json"
expect_error "stability larger than the dataset" "stability 9: the dataset has 3 items" dataset --scene sweep_chair "${objects[@]}" -o "$out/ds" --stability 9
"$bin" retrieve "$out/ds" -q > /dev/null 2> "$out/err"
check "retrieve exits 0" test $? -eq 0
for f in map.csv pr_curve.csv pr_curve.svg; do check "retrieve writes $f" test -s "$out/ds/analysis/$f"; done
"$bin" embed "$out/ds" -o "$out/emb" -q > /dev/null 2> "$out/err"
check "embed exits 0" test $? -eq 0
for f in embedding.csv embedding.svg distances.svg class_ratio.csv; do check "embed writes $f" test -s "$out/emb/$f"; done
"$bin" predict "$out/ds" -o "$out/pred" -q > /dev/null 2> "$out/err"
check "predict exits 0" test $? -eq 0
for f in predict.csv predict.svg; do check "predict writes $f" test -s "$out/pred/$f"; done
"$bin" retrieve "$out/ds" --descriptor signature,d2,lfd -o "$out/cmp" -q > "$out/cmp.txt" 2> "$out/err"
check "retrieve compares descriptors" grep -q "^  lfd  *mAP" "$out/cmp.txt"
check "retrieve writes pr_compare.svg" grep -q "lfd (mAP" "$out/cmp/pr_compare.svg"
check "lfd_cache written" test "$(ls "$out/cmp/lfd_cache" | wc -l)" -eq 3
expect_error "an unknown descriptor" "signature, d2 or lfd" retrieve "$out/ds" --descriptor zernike
expect_error "weights with lfd" "apply to signatures" embed "$out/ds" --descriptor lfd --weights dilatation=1
expect_error "retrieve of a folder without index" "index.jsonl" retrieve "$out/sal"
# One class only: retrieval and prediction figures would be meaningless (mAP 1), so they are
# refused saying what is missing; the embedding is made without class ratios.
"$bin" dataset --scene sweep_chair --objects 'builtin:chair?seed=1' --objects 'builtin:chair?seed=2' -o "$out/ds1" -q > /dev/null 2>&1
expect_error "retrieve of one class" "needs at least two labelled classes; 0 of 2 items have no label and 1 classes are named" retrieve "$out/ds1"
expect_error "predict of one class" "prediction needs at least two labelled classes" predict "$out/ds1"
"$bin" embed "$out/ds1" -o "$out/emb1" > "$out/emb1.txt" 2>&1
check "embed of one class exits 0" test $? -eq 0
check "embed of one class says the ratios are not computed" grep -q "class ratios: not computed" "$out/emb1.txt"
expect_error "bad shard" "--shard" dataset --scene sweep_chair --objects builtin:box --shard 2/2 -o "$out/x"

# Two shards merged give the unsharded index byte for byte.
for k in 0 1; do
  "$bin" dataset --scene sweep_chair "${objects[@]}" --shard $k/2 -o "$out/sh$k" -q > /dev/null 2> "$out/err"
  check "dataset shard $k/2 exits 0" test $? -eq 0
done
"$bin" dataset merge "$out/sh0" "$out/sh1" -o "$out/merged" -q > /dev/null 2> "$out/err"
check "dataset merge exits 0" test $? -eq 0
check "merged index equals the unsharded one" cmp -s "$out/ds/index.jsonl" "$out/merged/index.jsonl"

# A skinned scene (procedural humanoid walking over a floor).
"$bin" run walk_floor -o "$out/walk" -q --no-visuals > /dev/null 2> "$out/err"
check "run walk_floor exits 0" test $? -eq 0
check "run walk_floor writes a signature" test -s "$out/walk/signature.sig"
printf '{"object": {"mesh": "builtin:floor"}, "drivers": [{"type": "skinned", "rig": "humanoid", "action": "jump"}]}' > "$out/jump.json"
expect_error "unknown rig action" "/drivers/0/action" run "$out/jump.json" -o "$out/x"

# Ergonomics: version, the library listing, dry runs and --set overrides.
check "--version prints the version" test "$("$bin" --version)" = "landscape 0.5.0"
"$bin" list > "$out/list.txt"
check "list exits 0" test $? -eq 0
check "list names pour_cup with its description" grep -q "^  pour_cup  *The default scene" "$out/list.txt"
check "list names the dataset specs" grep -q "^  seating  *Sitting only" "$out/list.txt"
"$bin" dataset seating -o "$out/seating" --shard 0/9 -q > /dev/null 2> "$out/err"
check "dataset takes a library spec by name" grep -q '"label":"chair"' "$out/seating/index.jsonl"
"$bin" run --dry-run -o "$out/dry" > "$out/dry.txt" 2>&1
check "run without a scene is pour_cup" grep -q "^scene pour_cup" "$out/dry.txt"
check "a dry run counts the SPH particles" grep -q "boundary particles" "$out/dry.txt"
check "a dry run writes nothing" test ! -e "$out/dry"
"$bin" run sweep_chair --dry-run --set capture/duration_seconds=1 --set /drivers/0/particle_count=500 > "$out/set.txt" 2>&1
check "--set changes the capture" grep -q "41 frames, 1 s" "$out/set.txt"
check "--set changes the driver" grep -q "rigid, 500 motion particles" "$out/set.txt"
"$bin" run sweep_chair -o "$out/set" -q --no-visuals --set capture/duration_seconds=0.5 > /dev/null 2>&1
check "a run with --set records its frames" grep -q '"frames": 21' "$out/set/run.json"
expect_error "--set of an unknown key" "/capture/duraton_seconds: unknown key" run sweep_chair --dry-run --set capture/duraton_seconds=1
expect_error "--set past an array" "--set 'drivers/3/particle_count=1': /drivers has 1 elements" run sweep_chair --dry-run --set drivers/3/particle_count=1
expect_error "--set of a wrong type" "/capture/duration_seconds" run sweep_chair --dry-run --set capture/duration_seconds=long
expect_error "--set without a value" "expected pointer=value" run sweep_chair --dry-run --set capture

# inspect: a closed and an open tetrahedron, a signature, a dataset spec (the wrong kind).
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n' > "$out/tet.obj"
head -7 "$out/tet.obj" > "$out/tet_open.obj"
"$bin" inspect "$out/tet.obj" > "$out/inspect.txt" 2>&1
check "inspect finds the tetrahedron closed" grep -q "surface  *closed, 1 component" "$out/inspect.txt"
"$bin" inspect "$out/tet_open.obj" > "$out/inspect.txt" 2>&1
check "inspect finds the open one's 3 boundary edges" grep -q "open: 3 boundary edges" "$out/inspect.txt"
"$bin" inspect "$out/tet.obj" > "$out/inspect.txt" 2>&1
check "inspect: a tetrahedron has no opening" grep -q "opening (z up)  *none" "$out/inspect.txt"
# An open square cone, apex down: water stands in it, over its centre.
printf 'v 0.5 0.5 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 3 2
f 1 4 3
f 1 5 4
f 1 2 5
' > "$out/cone.obj"
"$bin" inspect "$out/cone.obj" > "$out/inspect.txt" 2>&1
check "inspect: the open cone's opening is at its centre" grep -q "opening (z up)  *centre (0.5, 0.5)" "$out/inspect.txt"
"$bin" run pour_cup --dry-run --set object/transform/scale=0.5 > "$out/thin.txt" 2>&1
check "--dry-run warns of walls thinner than the fluid's 2r" grep -q "warning: .*pour_cup.json: /drivers/0: the object's wall is thinner than the fluid particles' diameter 2r = 0.02 m" "$out/thin.txt"
"$bin" inspect "$out/t1/signature.sig" > "$out/inspect.txt" 2>&1
check "inspect summarises a signature" grep -q "scene           sweep_chair" "$out/inspect.txt"
if [ -f /usr/share/assimp/models/BVH/01_01.bvh ]; then
  "$bin" inspect /usr/share/assimp/models/BVH/01_01.bvh > "$out/inspect.txt" 2>&1
  check "inspect gives an animation's bounds over its clip" grep -q "over the clip \[" "$out/inspect.txt"
fi
expect_error "inspect of a dataset spec" "a dataset spec, not a mesh" inspect "$scenes_dir/../datasets/seating.json"

finish
