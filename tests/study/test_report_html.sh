#!/usr/bin/env bash
# report.html renders in a real headless browser (issue 17): Debian's chromium opens the page
# from a small run (tables test's run + figures.sh), with no network; no image may be broken and
# no error reach the console; a screenshot goes to OUTPUT_DIR/report.png. A page with a missing
# image must be caught (the check can fail). Skips (exit 77) without chromium or gnuplot.
set -euo pipefail
B=$(realpath "${1:?usage: test_report_html.sh BIN_DIR OUTPUT_DIR}"); O=${2:?}; here=$(dirname "$0"); src=$here/../..
browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || { echo "SKIP: chromium not installed (scripts/deps.sh test installs it)"; exit 77; }
command -v gnuplot >/dev/null || { echo "SKIP: gnuplot not installed (scripts/deps.sh study)"; exit 77; }
T=$(mktemp -d); trap '[ -n "${KEEP:-}" ] || rm -rf "$T"' EXIT; mkdir -p "$O"
fail() { echo "FAIL: $*"; exit 1; }
REPORT_OUT=$T bash "$here/test_report_tables.sh" "$B" >/dev/null || fail "the report run failed"
mkdir -p "$T/out/figures"
"$B/draw-assembly" -q "$T/t.h5" --frame -1 --voids "$T/v.h5" -o "$T/out/figures/assembly_dense.svg"
mkdir -p "$T/out/dense"; cp "$T/e.csv" "$T/out/dense/entropy.csv"  # the entropy figures read it
bash "$src/scripts/figures.sh" "$T/out" 2>"$T/fig.log" || fail "figures.sh: $(tail -3 "$T/fig.log")"
[ -s "$T/out/report.html" ] || fail "figures.sh wrote no report.html"
# same tables, same bytes: a second run in another folder gives identical figures and page
cp -r "$T/out" "$T/again"; rm -f "$T/again/report.html" "$T/again"/figures/*.png "$T/again"/figures/*.svg
cp "$T/out/figures/assembly_dense.svg" "$T/again/figures/"
bash "$src/scripts/figures.sh" "$T/again" 2>"$T/fig2.log" || fail "figures.sh (second run): $(tail -3 "$T/fig2.log")"
for f in "$T/out/report.html" "$T"/out/figures/*; do
  cmp -s "$f" "$T/again/${f#"$T/out/"}" || fail "figures.sh is not reproducible: ${f#"$T/out/"} differs between two runs"
done
! grep -Eq '(src|href)="(https?:)?//' "$T/out/report.html" || fail "report.html refers to the network"
n_md=$(grep -o '!\[[^]]*\]([^)]*)' "$T/out/report.md" | wc -l)
n_missing=$(grep -o 'class="missing"' "$T/out/report.html" | wc -l)  # figures without data (named in place)

# probe: a copy of the page that records errors and broken images into the DOM chromium dumps
probe() {  # page.html -> prints the JSON verdict
  local page=$1 p="${1%.html}.probe.html"
  sed 's|<head>|<head><script>window.__e=[];addEventListener("error",e=>__e.push(String(e.message\|\|(e.target\&\&e.target.src)\|\|"error").slice(0,80)),true);const __c=console.error;console.error=(...a)=>{__e.push(a.join(" "));__c(...a)};addEventListener("load",()=>{const b=[...document.images].filter(i=>!(i.complete\&\&i.naturalWidth>0)).map(i=>i.alt);document.body.setAttribute("data-check",JSON.stringify({images:document.images.length,broken:b,errors:__e}))});</script>|' "$page" >"$p"
  timeout 120 "$browser" --headless --no-sandbox --disable-gpu --no-first-run --user-data-dir="$T/profile" \
    --virtual-time-budget=10000 --enable-logging=stderr --v=0 --dump-dom "file://$p" 2>"$p.log" |
    sed -n 's/.*data-check="\([^"]*\)".*/\1/p' | sed 's/&quot;/"/g'
}
v=$(probe "$T/out/report.html")
[ -n "$v" ] || fail "chromium gave no verdict: $(tail -3 "$T/out/report.probe.html.log")"
python3 -c "
import json, sys
v = json.loads(sys.argv[1]); n = int(sys.argv[2]); missing = int(sys.argv[3])
assert n >= 8 and v['images'] + missing == n and v['images'] >= 6, f'{v[\"images\"]} images in the page ({missing} without data), {n} in report.md'
assert not v['broken'], f'broken images: {v[\"broken\"]}'
assert not v['errors'], f'console errors: {v[\"errors\"]}'
" "$v" "$n_md" "$n_missing" || fail "report.html: $v"
! grep -q 'CONSOLE.*ERROR\|Uncaught' "$T/out/report.probe.html.log" || fail "console error: $(grep -m1 CONSOLE "$T/out/report.probe.html.log")"
# the check catches a broken image
printf '<!DOCTYPE html><html><head></head><body><img alt="gone" src="missing.svg"></body></html>\n' >"$T/bad.html"
probe "$T/bad.html" | grep -q '"broken":\["gone"\]' || fail "a missing image went unnoticed"
timeout 120 "$browser" --headless --no-sandbox --disable-gpu --no-first-run --user-data-dir="$T/profile" --hide-scrollbars \
  --window-size=1280,4000 --screenshot="$O/report.png" "file://$T/out/report.html" 2>/dev/null
[ -s "$O/report.png" ] || fail "no screenshot"
echo "report.html: $((n_md - n_missing)) of $n_md figures inline, none broken, no console error; screenshot $O/report.png"
