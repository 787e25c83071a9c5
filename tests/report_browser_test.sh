#!/usr/bin/env bash
# `landscape report` as a user opens it: a real dataset (three chairs, a box, a bench and an
# object that fails), its page rendered by Debian's headless Chromium, checked for console
# errors, for the script's count of item rows, and by a screenshot that must show the
# figures (the palette's colours) and the previews (not a blank page). The checker is checked
# too: a copy of the page with a broken script must be caught.
# Usage: report_browser_test.sh LANDSCAPE_BINARY OUTPUT_DIR. Exit 77 (skipped) without Chromium.
set -u
bin="$1"; out="$2"
chromium=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$chromium" ]; then
  echo "SKIPPED: no chromium on PATH (scripts/setup.sh installs Debian's chromium)"
  exit 77
fi
rm -rf "$out"; mkdir -p "$out"
source "$(dirname "$0")/check_lib.sh"

echo "not a mesh" > "$out/broken.obj"
"$bin" dataset --scene sweep_chair --objects 'builtin:chair?seed=1' --objects 'builtin:chair?seed=2' \
  --objects 'builtin:chair?seed=3' --objects builtin:box --objects builtin:bench \
  --objects "$out/broken.obj" -o "$out/ds" -q > /dev/null 2> "$out/err"
check "dataset runs (one item fails)" grep -q '"status":"failed"' "$out/ds/index.jsonl"
done_items=$(grep -c '"status":"done"' "$out/ds/index.jsonl")
check "five items are done" test "$done_items" -eq 5
"$bin" report "$out/ds" -q 2> "$out/err"
check "report exits 0" test $? -eq 0
page="$out/ds/report.html"
check "report writes DATASET/report.html" test -s "$page"
check "the page lists the failed item" grep -q "broken" "$page"

# render FILE NAME: the DOM after scripts ran, a screenshot, and Chromium's log.
render() {
  local file="$1" name="$2"
  local flags=(--headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run
               --user-data-dir="$out/profile" --enable-logging=stderr --v=0
               --virtual-time-budget=5000)
  "$chromium" "${flags[@]}" --dump-dom "file://$file" > "$out/$name.dom" 2> "$out/$name.log"
  "$chromium" "${flags[@]}" --window-size=1400,2200 --screenshot="$out/$name.png" \
    "file://$file" > /dev/null 2>> "$out/$name.log"
}
# Console messages reach Chromium's log as "...:CONSOLE(line)] ..."; the page logs nothing,
# so any such line is an error.
console_clean() { ! grep -q ":CONSOLE" "$out/$1.log"; }
console_dirty() { grep -q ":CONSOLE" "$out/$1.log"; }

render "$page" page
check "no console messages" console_clean page
check "the script ran over every item row" grep -q "data-ready=\"$done_items\"" "$out/page.dom"
check "the page shows all items" grep -q "$done_items of $done_items items shown" "$out/page.dom"
check "one row per item" test "$(grep -o '<tr class="item"' "$out/page.dom" | wc -l)" -eq "$done_items"
check "a thumbnail per item" test "$(grep -o 'src="data:image/png;base64' "$out/page.dom" | wc -l)" -eq "$done_items"
check "screenshot written" test -s "$out/page.png"

# The screenshot: not blank, the class colours of the embedding and PR plots present, and
# the previews' grey object shading present.
/usr/bin/python3 - "$out/page.png" > "$out/pixels.txt" 2>&1 <<'EOF'
import sys
from PIL import Image
im = Image.open(sys.argv[1]).convert("RGB")
px = list(im.getdata())
def near(p, c, tol=12):
    return all(abs(a - b) <= tol for a, b in zip(p, c))
nonwhite = sum(1 for p in px if min(p) < 235) / len(px)
blue = sum(1 for p in px if near(p, (78, 121, 167)))      # palette colour 0
orange = sum(1 for p in px if near(p, (242, 142, 43)))    # palette colour 1
greys = sum(1 for p in px if max(p) - min(p) < 6 and 90 < p[0] < 200)
print(f"size {im.size} nonwhite {nonwhite:.3f} blue {blue} orange {orange} grey {greys}")
ok = im.size == (1400, 2200) and nonwhite > 0.04 and blue > 40 and orange > 40 and greys > 2000
sys.exit(0 if ok else 1)
EOF
check "screenshot shows figures and previews ($(cat "$out/pixels.txt"))" test $? -eq 0

# The checker itself: a page whose script throws must be caught.
sed 's|</body>|<script>notDefinedAnywhere();</script></body>|' "$page" > "$out/broken_page.html"
render "$out/broken_page.html" broken
check "a broken script is caught" console_dirty broken

finish
