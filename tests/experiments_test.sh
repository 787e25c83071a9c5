#!/usr/bin/env bash
# `landscape experiments run all --reduced`: every experiment writes its result.md, plot and
# CSV, and its numbers hold bounds that can fail (docs/paper_results.md has the full runs).
# Usage: experiments_test.sh LANDSCAPE_BINARY OUTPUT_DIR
set -u
bin="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
source "$(dirname "$0")/check_lib.sh"
# holds FILE AWK_CONDITION: some row of the CSV (after its header) satisfies the condition.
holds() { awk -F, "NR > 1 && $2 { found = 1 } END { exit !found }" "$1"; }

"$bin" experiments list > "$out/list.txt"
check "list names ten experiments" test "$(grep -c '^  [a-z]' "$out/list.txt")" -eq 10
"$bin" experiments run all --reduced -o "$out" -q > "$out/run.txt" 2> "$out/err"
check "run all --reduced exits 0 ($(tail -1 "$out/err"))" test $? -eq 0
for e in orientation retrieval prediction timing parameters/particles parameters/levels two_drivers speed field_resolution weights margin; do
  check "$e writes result.md" grep -q "^# " "$out/$e/result.md"
done
check "orientation writes distances.svg" grep -q "<svg" "$out/orientation/distances.svg"
check "retrieval writes its PR plots" grep -q "lfd (mAP" "$out/retrieval/pr_body.svg"
check "prediction writes prediction.svg" grep -q "k = 8" "$out/prediction/prediction.svg"

o="$out/orientation/orientation.csv"
between=$(awk -F, '$2 == "between" { print $4 }' "$o")
# Turning the bottle about its up axis changes its signature far less than swapping the
# object; tilting it changes more than turning it.
check "bottle T1 < 0.25 x mug-bottle distance" holds "$o" "\$1 == \"bottle\" && \$2 == \"T1\" && \$4 < 0.25 * $between"
check "bottle T2 > bottle T1" awk -F, '$1 == "bottle" && $2 == "T1" { t1 = $4 } $1 == "bottle" && $2 == "T2" { t2 = $4 } END { exit !(t2 > t1) }' "$o"
r="$out/retrieval/retrieval.csv"
# On sit / lie / walk the signature retrieves better than either geometry baseline.
check "body: signature mAP > D2 and LFD" awk -F, '$1 == "body" { m[$2] = $3 } END { exit !(m["signature"] > m["d2"] && m["signature"] > m["lfd"]) }' "$r"
p="$out/prediction/prediction.csv"
# The paper: 60 % precision at 50 % recall from the first span, rising with more spans.
check "prediction from 1 span: precision at 50 % recall >= 0.6" holds "$p" "\$1 == 1 && \$2 >= 0.6"
check "prediction from all 8 spans: precision at 50 % recall >= 0.9" holds "$p" "\$1 == 8 && \$2 >= 0.9"
t="$out/timing/timing.csv"
check "timing: a row per scene with sensors and a signature time" test "$(awk -F, 'NR > 1 && $3 > 1000 && $8 > 0' "$t" | wc -l)" -eq 2

# Fluid, hand and both at once form three separate groups.
check "two drivers: each configuration's ratio > 1.5" awk -F, 'NR > 1 { n++; if ($5 <= 1.5) bad = 1 } END { exit !(n == 3 && !bad) }' "$out/two_drivers/two_drivers.csv"
check "two drivers: mds.svg" grep -q "hand+fluid" "$out/two_drivers/mds.svg"
s="$out/speed/speed.csv"
# Time-variant signatures see the speed, normalized ones (nearly) do not.
check "speed: time-variant 1x-4x > 4 x normalized 1x-4x" awk -F, '$3 == 1 && $4 == 4 { d[$1] = $5 } END { exit !(d["time_variant"] > 4 * d["normalized"]) }' "$s"
# Each sweep keeps sit / lie / walk apart at every setting, and the setting is applied (the
# figures differ between its values).
for f in parameters/particles/particles parameters/levels/levels field_resolution/field_resolution; do
  check "$f: every setting separates (mAP >= 0.8, ratio > 2)" awk -F, 'NR > 1 { n++; if ($2 < 0.8 || $3 <= 2) bad = 1 } END { exit !(n == 2 && !bad) }' "$out/$f.csv"
  check "$f: the setting changes the signatures" awk -F, 'NR == 2 { r = $3 } NR == 3 { exit !($3 != r) }' "$out/$f.csv"
done

# Weights: the joint fit starts at the paper's weights and keeps only gains, so in-sample it
# is no worse on average; its weights file gives `retrieve` the mAP the experiment reports.
w="$out/weights/weights.csv"
check "weights: four protocols per dataset" test "$(awk -F, '$2 == "paper" || $2 == "uniform" || $2 == "other_families" || $2 == "all_families"' "$w" | wc -l)" -eq 8
check "weights: fitted on all families >= the paper's weights (mean in-sample mAP)" awk -F, '$2 == "paper" { p += $3 } $2 == "all_families" { a += $3 } END { exit !(a >= p) }' "$w"
"$bin" retrieve "$out/weights/body" --weights-file "$out/weights/weights_all_families.json" -q -o "$out/weights/body_check" > "$out/weights/retrieve.txt"
check "weights: retrieve --weights-file reproduces the fitted mAP on body" awk -F, -v got="$(awk '$1 == "overall" { print $3 }' "$out/weights/retrieve.txt")" '$1 == "body" && $2 == "all_families" { exit !(got - $3 < 1e-5 && $3 - got < 1e-5) }' "$w"

# Margin: coarser histograms separate seating's classes further (ratio at 4 bins > at 16),
# and the 16-bin row is the signature's default figure (as retrieval reports it).
m="$out/margin/margin.csv"
check "margin: seating's ratio grows from 16 to 4 bins" awk -F, '$1 == "seating" && $3 == 1 { r1 = $5 } $1 == "seating" && $3 == 4 { r4 = $5 } END { exit !(r4 > r1) }' "$m"
check "margin: body's 16-bin mAP is retrieval's" awk -F, -v want="$(awk -F, '$1 == "body" && $2 == "signature" { print $3 }' "$r")" '$1 == "body" && $3 == 1 { exit !($4 - want < 1e-5 && want - $4 < 1e-5) }' "$m"

finish
