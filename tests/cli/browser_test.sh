#!/usr/bin/env bash
# The report's page as a reader meets it, in headless Chromium (issue 19): the demo study and
# one study per paper (Agrawal & Chen 2004: uqp-five-tones; Hätönen et al. 2007:
# naval-mount-adjoint; Hampton et al. 1992: hampton-table1 with --table1), each with shortened
# durations. For each report:
#   - screenshots at 1280 and 400 px width (kept in $VIBISO_BROWSER_SHOTS when set, to look at);
#   - no element wider than the viewport at 400 px: a copy of the page gets a script that
#     measures every element (getBoundingClientRect, the document's scrollWidth) and writes
#     the result into the DOM, read back with --dump-dom; content inside a box that scrolls
#     (a wide table's div.scroll) counts as inside when the box itself fits;
#   - printed to PDF (--print-to-pdf --no-pdf-header-footer), the text read back with
#     pdftotext: every word of every table header cell is there as often as the headers hold
#     it (a table cut at the page edge loses its last columns' words), the page count within
#     the study's budget;
#   - the demo's index.html within its weight budget (500 kB).
# Skipped (exit 77, ctest SKIP_RETURN_CODE) when chromium, pdftotext or gnuplot is missing
# (scripts/install-deps.sh --browser installs the first two).
#   browser_test.sh VIBISO SRC
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3
[[ "$VIBISO" == /* ]] || VIBISO="$PWD/$VIBISO"
CHROMIUM="${VIBISO_CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}"
for tool in "$CHROMIUM" pdftotext pdfinfo gnuplot; do
  if [[ -z "$tool" ]] || ! command -v "$tool" >/dev/null; then
    echo "skip: ${tool:-chromium} not installed (scripts/install-deps.sh --browser installs" \
      "chromium and poppler-utils; gnuplot-nox draws the figures); the browser checks did not run"
    exit 77
  fi
done

# The demo page's budget, bytes: figures linked rather than inlined keep it far below (48 kB
# measured; 2.0 MB when 29 SVGs were inlined). The figures the page loads have their own budget
# (0.8 MB measured, 12 SVGs).
DEMO_HTML_BUDGET=500000
DEMO_FIGURES_BUDGET=1500000
# Printed pages per study: the demo printed 24 pages before the print stylesheet, 12 with it and
# figures two abreast (five-tones 20, naval 16, hampton 11); the budgets leave room for a figure
# more, not for a page per table again. naval: 18 since its report replays the paper's design
# against its model too (one run more) and adds the --hatonen2007 section (three tables).
# five-tones: 22 since it replays eq. 32 as printed beside the default law (one more run).
declare -A PAGE_BUDGET=([demo]=13 [five-tones]=23 [naval]=19 [hampton]=12)

browser() {
  # A fresh profile per call: no state shared between runs or with a user's browser.
  local profile
  profile="$(mktemp -d "$WORK/profile.XXXXXX")"
  timeout 120 "$CHROMIUM" --headless --no-sandbox --disable-gpu --hide-scrollbars \
    --user-data-dir="$profile" --no-first-run --disable-extensions "$@" 2>>"$WORK/chromium.log"
}

# Headless Chromium lays a page out at least 500 px wide whatever --window-size says (a
# 400 px screenshot is a crop of a 500 px layout), so the phone width is an iframe 400 px
# wide: its media queries and layout see a 400 px viewport.
frame() {  # frame PAGE_FILE_NAME WIDTH HEIGHT > wrapper html (in the page's folder)
  cat <<EOF
<!DOCTYPE html><html><head><meta charset="utf-8"></head>
<body style="margin:0"><iframe src="$1" style="border:0;width:$2px;height:$3px;display:block"></iframe>
<pre id="overflow-probe"></pre>
<script>addEventListener("message", function (e) {
  document.getElementById("overflow-probe").textContent = e.data; });</script>
</body></html>
EOF
}

# The overflow probe, put before </body> of a copy of the page: after everything loaded
# (linked figures too), every visible element's box against the viewport, sent to the frame's
# parent. Content inside a box that scrolls horizontally (a wide table's div.scroll) is the
# box's business: the box itself is measured.
cat >"$WORK/probe.html" <<'EOF'
<script>
addEventListener("load", function () {
  var vw = document.documentElement.clientWidth, bad = [];
  function inScrollBox(e) {
    for (var p = e.parentElement; p && p !== document.body; p = p.parentElement) {
      var o = getComputedStyle(p).overflowX;
      if (o === "auto" || o === "scroll" || o === "hidden") return true;
    }
    return false;
  }
  function name(e) {
    return e.tagName.toLowerCase() + (e.id ? "#" + e.id : "") +
        (typeof e.className === "string" && e.className ? "." + e.className : "");
  }
  var all = document.body.getElementsByTagName("*");
  for (var i = 0; i < all.length; ++i) {
    var e = all[i], r = e.getBoundingClientRect();
    if ((r.width === 0 && r.height === 0) || inScrollBox(e)) continue;
    if (r.right > vw + 1 || r.left < -1)
      bad.push(name(e) + " [" + Math.round(r.left) + ", " + Math.round(r.right) + "]");
  }
  parent.postMessage(JSON.stringify({viewport: vw,
      scrollWidth: document.documentElement.scrollWidth, overflowing: bad.slice(0, 20),
      count: bad.length}), "*");
});
</script>
EOF

# overflow_probe DIR PAGE: PAGE (a file in DIR) at 400 px; the probe's JSON in $WORK/probe.json.
overflow_probe() {
  local dir="$1" page="$2"
  local copy="$dir/.overflow-probe.html" wrapper="$dir/.frame-probe.html"
  $PY - "$dir/$page" "$WORK/probe.html" "$copy" <<'PYEOF'
import sys
page, probe, out = sys.argv[1:]
text = open(page, encoding="utf-8").read()
at = text.rfind("</body>")
open(out, "w", encoding="utf-8").write(text[:at] + open(probe).read() + text[at:])
PYEOF
  frame .overflow-probe.html 400 900 >"$wrapper"
  browser --dump-dom --window-size=500,900 --virtual-time-budget=10000 "file://$wrapper" \
    >"$WORK/dom.html"
  rm -f "$copy" "$wrapper"
  $PY - "$WORK/dom.html" >"$WORK/probe.json" <<'PYEOF'
import html, re, sys
m = re.search(r'<pre id="overflow-probe">(.*?)</pre>', open(sys.argv[1], encoding="utf-8").read(), re.S)
print(html.unescape(m.group(1)) if m else "{}")
PYEOF
}

# fits_400: exit 0 when $WORK/probe.json says nothing overflowed a 400 px viewport.
fits_400() {
  $PY - "$WORK/probe.json" <<'PYEOF'
import json, sys
r = json.load(open(sys.argv[1]))
if not r: sys.exit("the probe wrote no result (chromium failed?)")
print("viewport %d px, page %d px wide, %d overflowing" % (r["viewport"], r["scrollWidth"], r["count"]), file=sys.stderr)
if not 380 <= r["viewport"] <= 400: sys.exit("viewport %d px, expected 400" % r["viewport"])
if r["scrollWidth"] > r["viewport"] + 1 or r["count"]:
    sys.exit("page %d px wide in a %d px viewport; %d elements overflow: %s" % (
        r["scrollWidth"], r["viewport"], r["count"], "; ".join(r["overflowing"])))
PYEOF
}

# headers_whole PAGE TEXT: exit 0 when every word of every table header cell of PAGE is in
# TEXT (pdftotext of its print) at least as often as the headers hold it.
headers_whole() {
  $PY - "$1" "$2" <<'PYEOF'
import collections, html.parser, re, sys
page, text = sys.argv[1:]
class Heads(html.parser.HTMLParser):
    def __init__(self):
        super().__init__(); self.cells = []; self.inth = False; self.table = ""
    def handle_starttag(self, tag, attrs):
        if tag == "table": self.table = dict(attrs).get("id", "")
        if tag == "th": self.inth = True; self.cells.append((self.table, ""))
    def handle_endtag(self, tag):
        if tag == "th": self.inth = False
    def handle_data(self, data):
        if self.inth: self.cells[-1] = (self.cells[-1][0], self.cells[-1][1] + data)
h = Heads(); h.feed(open(page, encoding="utf-8").read())
if not h.cells: sys.exit("no table header cells in the page")
# A header cell may wrap over lines in the PDF: compare words, not cells.
words = collections.Counter(re.findall(r"\S+", open(text, encoding="utf-8").read()))
need, where = collections.Counter(), {}
for table, cell in h.cells:
    for w in re.findall(r"\S+", cell):
        need[w] += 1; where.setdefault(w, (table, cell))
missing = ["%r (table %s, header %r): %d of %d" % (w, *where[w], words[w], n)
           for w, n in need.items() if words[w] < n]
if missing: sys.exit("header words missing from the printed text: " + "; ".join(missing[:10]))
PYEOF
}

# The checks can fail: a page with a 600 px box overflows at 400 px, and a table cut by its
# box when printed loses header words.
mkdir -p "$WORK/control"
cat >"$WORK/control/wide.html" <<'EOF'
<!DOCTYPE html><html><head><meta name="viewport" content="width=device-width"></head>
<body><p>fits</p><div style="width:600px">too wide</div></body></html>
EOF
overflow_probe "$WORK/control" wide.html
expect_exit 1 "control: a 600 px box is reported at 400 px" -- fits_400
cat >"$WORK/control/clipped.html" <<'EOF'
<!DOCTYPE html><html><body><div style="width:300px;overflow:hidden"><table><thead><tr>
<th>first</th><th>second</th><th style="padding-left:2000px">farright</th></tr></thead>
<tbody><tr><td>1</td><td>2</td><td>3</td></tr></tbody></table></div></body></html>
EOF
browser --print-to-pdf="$WORK/control/clipped.pdf" --no-pdf-header-footer \
  "file://$WORK/control/clipped.html" >/dev/null
pdftotext "$WORK/control/clipped.pdf" "$WORK/control/clipped.txt"
expect_exit 1 "control: a clipped header is reported" -- \
  headers_whole "$WORK/control/clipped.html" "$WORK/control/clipped.txt"

check_report() {
  local study="$1" dir="$2"
  local html="$dir/index.html"
  [[ -s "$html" ]] || { fail "$study: no $html"; return; }
  pass
  # Screenshots (the page's top; the whole is in the PDF): 1280 px directly, 400 px framed.
  local shots="${VIBISO_BROWSER_SHOTS:-$WORK/shots}"
  mkdir -p "$shots"
  browser --screenshot="$shots/$study-1280.png" --window-size=1280,2000 "file://$html" >/dev/null
  frame index.html 400 2000 >"$dir/.frame-shot.html"
  browser --screenshot="$shots/$study-400.png" --window-size=400,2000 \
    "file://$dir/.frame-shot.html" >/dev/null
  rm -f "$dir/.frame-shot.html"
  for w in 1280 400; do
    [[ -s "$shots/$study-$w.png" ]] && pass || fail "$study: no screenshot at $w px"
  done
  overflow_probe "$dir" index.html
  expect_exit 0 "$study: nothing wider than 400 px" -- fits_400
  echo "$study: $(cat "$WORK/err")" >&2
  # Print to PDF, read back.
  local pdf="$shots/$study.pdf"
  browser --print-to-pdf="$pdf" --no-pdf-header-footer "file://$html" >/dev/null
  [[ -s "$pdf" ]] && pass || { fail "$study: no PDF printed"; return; }
  pdftotext "$pdf" "$WORK/$study.txt"
  local pages
  pages=$(pdfinfo "$pdf" | awk '/^Pages:/ {print $2}')
  echo "$study: $(stat -c %s "$html") bytes of index.html, $pages printed pages" >&2
  [[ "$pages" -le "${PAGE_BUDGET[$study]}" ]] && pass ||
    fail "$study: $pages printed pages, budget ${PAGE_BUDGET[$study]}"
  expect_exit 0 "$study: every table header whole in the PDF" -- \
    headers_whole "$html" "$WORK/$study.txt"
}

STUDIES=(
  "demo uqp-fixed-tone DURATION=6"
  "five-tones uqp-five-tones DURATION=6"
  "naval naval-mount-adjoint DURATION=6"
  "hampton hampton-table1 DURATION=20"
)
for entry in "${STUDIES[@]}"; do
  read -r study pipeline vars <<<"$entry"
  start=$SECONDS
  expect_exit 0 "$study: the study ($pipeline $vars)" -- make --no-print-directory -C \
    "$SRC/pipelines/$pipeline" VIBISO="$VIBISO" OUT="$WORK/$study" WORK="$WORK/$study-work" \
    REPORT_FLAGS=--no-pdf $vars all
  echo "$study: study made in $((SECONDS - start)) s" >&2
  start=$SECONDS
  check_report "$study" "$WORK/$study"
  echo "$study: browser checks in $((SECONDS - start)) s" >&2
done

size=$(stat -c %s "$WORK/demo/index.html" 2>/dev/null || echo 0)
[[ $size -gt 0 && $size -le $DEMO_HTML_BUDGET ]] && pass ||
  fail "demo: index.html is $size bytes, budget $DEMO_HTML_BUDGET (figures linked, not inlined)"
# Every image the page links, once: what a reader's browser loads.
figures=0
while read -r src; do
  figures=$((figures + $(stat -c %s "$WORK/demo/$src" 2>/dev/null || echo 0)))
done < <(grep -o '<img [^>]*src="[^"]*"' "$WORK/demo/index.html" | sed 's/.*src="//; s/"$//' | sort -u)
echo "demo: the page loads $figures bytes of figures" >&2
[[ $figures -gt 0 && $figures -le $DEMO_FIGURES_BUDGET ]] && pass ||
  fail "demo: the page's figures are $figures bytes, budget $DEMO_FIGURES_BUDGET"

finish
