#!/usr/bin/env bash
# End-to-end test of `vibiso report`: small real inputs made by vibiso itself (a 3 s uqp-120hz
# log, a clear-box model, sincos / fdcb / adjoint replays, an lqff design), the report folder
# they give (every linked file exists, every figure linked as an SVG <img>, valid HTML with no external
# URL, the attenuation table equal to the replay files' metrics read by h5py), the many-runs
# rule, replacing an earlier report, and bad input (documented exit codes, one-line errors, no
# folder left behind, inputs untouched). Renders the page in a headless chromium when present.
#   report_test.sh VIBISO SRC
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3
[[ "$VIBISO" == /* ]] || VIBISO="$PWD/$VIBISO"  # the test works inside $WORK
cd "$WORK" || exit 1

# --- inputs -------------------------------------------------------------------------------------
expect_exit 0 "simulate" -- "$VIBISO" -q simulate --scenario uqp-120hz --duration 3 -o log.h5
expect_exit 0 "identify" -- "$VIBISO" -q identify log.h5 --order 20 -o model.h5
expect_exit 0 "synthesize sincos" -- "$VIBISO" -q synthesize model.h5 --method sincos -o sincos.h5
expect_exit 0 "synthesize fdcb" -- "$VIBISO" -q synthesize model.h5 --method fdcb -o fdcb.h5
expect_exit 0 "synthesize adjoint" -- \
  "$VIBISO" -q synthesize model.h5 --method adjoint --period 50 -o adjoint.h5
for m in sincos fdcb adjoint; do
  expect_exit 0 "replay $m" -- "$VIBISO" -q replay --model model.h5 --ff $m.h5 --log log.h5 -o run-$m.h5
done
expect_exit 0 "lqff design" -- \
  "$VIBISO" -q lqff --plant-model sdof --paper-units --w11 1 --w22 1 --w3 1 -o lqff.h5
INPUTS=(run-sincos.h5 run-fdcb.h5 run-adjoint.h5 model.h5 adjoint.h5 fdcb.h5 lqff.h5)
before=$(sha256sum "${INPUTS[@]}" log.h5)

# gnuplot missing: exit 5 naming the package, nothing written (also when it is installed).
expect_exit 5 "gnuplot missing" -- env VIBISO_GNUPLOT="$WORK/no-gnuplot" "$VIBISO" report run-sincos.h5 -o rep
expect_err_line "gnuplot-nox" "missing gnuplot names the Debian package"
expect_no_file rep "no folder without gnuplot"
if ! command -v gnuplot >/dev/null; then
  echo "skip: gnuplot (Debian gnuplot-nox) not installed; the report checks did not run"
  finish
  exit $?
fi

# --- the report ---------------------------------------------------------------------------------
expect_exit 0 "report with --json" -- \
  "$VIBISO" --json report "${INPUTS[@]}" --title "CLI test <report>" --table1 -o rep
cp out report.json
[[ -s err ]] && fail "--json report printed on stderr: $(head -c 300 err)" || pass
expect_exit 0 "report folder checks" -- $PY - rep report.json "${INPUTS[@]}" <<'PYEOF'
import csv, hashlib, html.parser, json, math, os, re, sys
import h5py

root, summary, inputs = sys.argv[1], json.load(open(sys.argv[2])), sys.argv[3:]
errors = []

# The summary lists exactly the files on disk.
on_disk = sorted(os.path.relpath(os.path.join(d, f), root)
                 for d, _, fs in os.walk(root) for f in fs)
if on_disk != sorted(summary["files"]):
    errors.append("summary files differ from disk: %s" % set(on_disk).symmetric_difference(summary["files"]))
for name in summary["figures"]:
    for ext in ("svg", "pdf"):
        if not os.path.getsize(os.path.join(root, "figures", name + "." + ext)):
            errors.append("empty figure file %s.%s" % (name, ext))
for name in summary["tables"]:
    for ext in ("csv", "tex"):
        if not os.path.exists(os.path.join(root, "tables", name + "." + ext)):
            errors.append("missing table file %s.%s" % (name, ext))
expected_figures = {"attenuation-per-run", "model-damping", "lqff-bode", "table1",
                    "run-sincos-time", "run-sincos-psd",
                    "run-fdcb-repetitions", "run-adjoint-directions"}
missing = expected_figures - set(summary["figures"])
if missing: errors.append("figures missing: %s" % missing)
expected_tables = {"attenuation", "model-modes", "lqff-gains", "lqff-poles", "table1", "inputs",
                   "adjoint-eigenvalues", "fdcb-eigenvalues", "run-adjoint-eigenvalues",
                   "run-adjoint-convergence"}
missing = expected_tables - set(summary["tables"])
if missing: errors.append("tables missing: %s" % missing)

# Checksums in the summary are the files' SHA-256.
for i in summary["inputs"]:
    if hashlib.sha256(open(i["path"], "rb").read()).hexdigest() != i["sha256"]:
        errors.append("sha256 of %s differs" % i["path"])
if [i["path"] for i in summary["inputs"]] != inputs:
    errors.append("inputs %s" % [i["path"] for i in summary["inputs"]])

# A strict HTML checker: doctype, balanced tags, unique ids, only local links.
VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source",
        "track", "wbr"}
class Checker(html.parser.HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.ids, self.links, self.doctype = [], set(), [], False
        self.figure, self.linked = None, {}
    def handle_decl(self, decl):
        self.doctype = self.doctype or decl.lower() == "doctype html"
    def attrs(self, tag, attrs):
        for k, v in attrs:
            v = v or ""
            if k == "id":
                if v in self.ids: errors.append("duplicate id %r" % v)
                self.ids.add(v)
            if k in ("href", "src", "xlink:href", "action", "srcset"):
                if re.match(r"^[a-z][a-z0-9+.-]*:|^//", v): errors.append("external URL %s=%r" % (k, v))
                elif not v.startswith("#"): self.links.append(v)
            if k == "style" and "url(" in v and "url(#" not in v:
                errors.append("style with url(): %r" % v)
        if tag == "script": errors.append("a <script> element")
    def handle_starttag(self, tag, attrs):
        self.attrs(tag, attrs)
        a = dict(attrs)
        if tag == "figure": self.figure = a.get("id", "")
        if tag == "img" and self.figure and a.get("src", "").endswith(".svg") and \
                a.get("width") and a.get("height") and a.get("alt"):
            self.linked[self.figure] = a["src"]
        if tag not in VOID: self.stack.append((tag, self.getpos()))
    def handle_startendtag(self, tag, attrs):
        self.attrs(tag, attrs)
    def handle_endtag(self, tag):
        if tag in VOID: return
        if not self.stack or self.stack[-1][0] != tag:
            errors.append("unbalanced </%s> at %s (open: %s)" % (tag, self.getpos(), self.stack[-3:]))
            return
        self.stack.pop()
        if tag == "figure": self.figure = None

text = open(os.path.join(root, "index.html"), encoding="utf-8").read()
c = Checker()
c.feed(text)
c.close()
if not c.doctype: errors.append("no <!DOCTYPE html>")
if c.stack: errors.append("unclosed tags: %s" % c.stack[:5])
if re.search(r"https?:", text): errors.append("index.html mentions http(s):")
for link in c.links:
    if not os.path.exists(os.path.join(root, link)): errors.append("index.html links missing %s" % link)
for name in summary["figures"]:
    if c.linked.get("figure-" + name) != "figures/%s.svg" % name:
        errors.append("figure %s not linked as <img> with size and alt text" % name)
    svg = open(os.path.join(root, "figures", name + ".svg"), encoding="utf-8").read()
    if "<title>Gnuplot</title>" in svg: errors.append("figure %s: tooltip 'Gnuplot'" % name)
    if re.search(r">-?[0-9.]+e[-+]?[0-9]+<", svg): errors.append("figure %s: exponent tick" % name)
if "<svg" in text: errors.append("index.html inlines <svg>")
if "CLI test &lt;report&gt;" not in text: errors.append("title not escaped")

md = open(os.path.join(root, "report.md"), encoding="utf-8").read()
for link in re.findall(r"\]\(([^)\s]+)\)", md):
    if not os.path.exists(os.path.join(root, link)): errors.append("report.md links missing %s" % link)
for name in summary["figures"]:
    if "figures/%s.svg" % name not in md: errors.append("report.md lacks figure %s" % name)

# The attenuation table equals each replay file's metrics at the printed precision (%.6g).
def same(cell, value):
    if value is None: return cell == ""
    return cell != "" and float(cell) == float("%.6g" % value)
rows = list(csv.DictReader(open(os.path.join(root, "tables", "attenuation.csv"), newline="")))
if len(rows) != 3: errors.append("attenuation rows %d" % len(rows))
for row in rows:
    # Paths are relative to the report's folder.
    if os.path.isabs(row["file"]): errors.append("absolute path in the table: %s" % row["file"])
    with h5py.File(os.path.join(root, row["file"]), "r") as f:
        m = json.loads(f["metrics"].attrs["json"])
        unit = list(f["u"].attrs["units"])[0]
    if row["method"] != m.get("method", row["method"]): errors.append("method")
    for col, key in [("attenuation [dB]", "attenuation_db"),
                     ("residual over noise [dB]", "residual_over_noise_db"),
                     ("convergence [s]", "convergence_time_s"),
                     ("largest actuator RMS [%s]" % unit, "actuator_rms"),
                     ("largest actuator peak [%s]" % unit, "actuator_peak"),
                     ("saturated fraction [1]", "saturated_fraction")]:
        if col not in row: errors.append("no column %r in %s" % (col, list(row))); continue
        if not same(row[col], m[key]): errors.append("%s %s: %r vs %r" % (row["file"], col, row[col], m[key]))
    for t in m["tones"]:
        col = "tone %s Hz reduction [dB]" % ("%.6g" % t["frequency_hz"])
        if col not in row: errors.append("no column %r" % col); continue
        if not same(row[col], t["tone_reduction_db"]): errors.append("%s %s" % (row["file"], col))

tex = open(os.path.join(root, "tables", "attenuation.tex")).read()
for rule in ("\\toprule", "\\midrule", "\\bottomrule"):
    if rule not in tex: errors.append("attenuation.tex lacks %s" % rule)
if "run-sincos" not in tex: errors.append("attenuation.tex lacks the run names")

for e in errors: print(e, file=sys.stderr)
sys.exit(1 if errors else 0)
PYEOF
[[ "$(sha256sum "${INPUTS[@]}" log.h5)" == "$before" ]] && pass || fail "the report changed an input"

# --- --figures all: the per-run envelope and actuator figures too ------------------------------
expect_exit 0 "report --figures all" -- \
  "$VIBISO" --json report run-sincos.h5 --figures all --figure-width 7.16 --font-size 9 --no-pdf -o all
cp out all.json
expect_exit 0 "all figures" -- $PY -c "
import json
s = json.load(open('$WORK/all.json'))
assert {'run-sincos-psd', 'run-sincos-time', 'run-sincos-envelope', 'run-sincos-actuator'} <= set(s['figures']), s['figures']
svg = open('$WORK/all/figures/run-sincos-psd.svg').read()
assert 'viewBox=\"0 0 687 ' in svg, svg[:300]  # 7.16 in at 96 px per inch
"
expect_exit 2 "report --figures bad" -- "$VIBISO" report run-sincos.h5 --figures some -o bad
expect_err_line "summary or all" "--figures names the choices"
expect_no_file bad "no folder for a bad --figures"

# --- SVG only, and replacing an earlier report --------------------------------------------------
expect_exit 0 "report --no-pdf replaces the earlier report" -- \
  "$VIBISO" -q report run-sincos.h5 --no-pdf -o rep
[[ -s err ]] && fail "--quiet report printed on stderr: $(head -c 300 err)" || pass
compgen -G "rep/figures/*.pdf" >/dev/null && fail "--no-pdf wrote PDFs" || pass
compgen -G "rep/figures/*.svg" >/dev/null && pass || fail "--no-pdf wrote no SVG"
[[ -e rep/tables/table1.csv ]] && fail "the earlier report's files survived" || pass
expect_no_file rep.tmp "no temporary after success"
expect_no_file rep.old "no earlier report left aside"

# --- many runs: one table and one summary plot, per-run figures for the first few --------------
for i in $(seq 1 8); do cp run-sincos.h5 "many-$i.h5"; done
expect_exit 0 "report of 8 runs with --max-run-figures 2" -- \
  "$VIBISO" --json report many-*.h5 --max-run-figures 2 --no-pdf -o many
cp out many.json
expect_exit 0 "many-runs rule" -- $PY -c "
import csv, json
s = json.load(open('$WORK/many.json'))
assert s['runs'] == 8 and s['runs_with_figures'] == 2, s
per_run = {f.split('-')[0] + '-' + f.split('-')[1] for f in s['figures'] if f.startswith('many-')}
assert per_run == {'many-1', 'many-2'}, per_run
assert 'attenuation-per-run' in s['figures']
rows = list(csv.DictReader(open('$WORK/many/tables/attenuation.csv')))
assert [r['run'] for r in rows] == ['many-%d' % i for i in range(1, 9)], rows
"
grep -q "first 2 of the 8 runs" many/index.html && pass || fail "index.html does not state the many-runs rule"

# --- errors -------------------------------------------------------------------------------------
expect_exit 3 "a log is not reportable" -- "$VIBISO" report log.h5 -o bad
expect_err_line "log\.h5: schema is 'vibiso\.log'.*vibiso\.replay, vibiso\.model and vibiso\.ff" "log error names file and schemas"
expect_no_file bad "no folder after a bad input"
expect_exit 3 "a missing input" -- "$VIBISO" report run-sincos.h5 nope.h5 -o bad
expect_err_line "nope\.h5" "missing input named"
expect_no_file bad "no folder after a missing input"
echo "not hdf5" >notes.txt
expect_exit 3 "a text file" -- "$VIBISO" report notes.txt -o bad
expect_err_line "notes\.txt" "text file named"
expect_exit 5 "-o below a file" -- "$VIBISO" report run-sincos.h5 -o notes.txt/rep
expect_err_line "notes\.txt" "unwritable -o named"
expect_exit 5 "-o in a missing directory" -- "$VIBISO" report run-sincos.h5 -o nodir/rep
expect_err_line "nodir.*does not exist" "missing output directory named"
expect_no_file nodir "no output directory made"
mkdir keep && echo precious >keep/thesis.tex
expect_exit 5 "-o a directory that is not a report" -- "$VIBISO" report run-sincos.h5 -o keep
expect_err_line "keep: exists and is neither empty nor an earlier report" "non-report folder refused"
[[ "$(cat keep/thesis.tex)" == precious ]] && pass || fail "a refused folder was changed"
expect_exit 5 "-o an input file" -- "$VIBISO" report run-sincos.h5 -o run-sincos.h5
expect_exit 2 "no inputs" -- "$VIBISO" report -o bad
expect_err_line "no input files" "no inputs named"
expect_exit 2 "unknown option" -- "$VIBISO" report run-sincos.h5 --bogus -o bad
expect_no_file bad "no folder after usage errors"
[[ "$(sha256sum "${INPUTS[@]}" log.h5)" == "$before" ]] && pass || fail "a failed report changed an input"

# --- headless browser (optional) ----------------------------------------------------------------
CHROMIUM=/usr/bin/chromium
if [[ -x "$CHROMIUM" ]]; then
  expect_exit 0 "full report for the browser" -- "$VIBISO" -q report "${INPUTS[@]}" --no-pdf -o browse
  timeout 120 "$CHROMIUM" --headless --no-sandbox --disable-gpu --screenshot="$WORK/shot.png" \
    --window-size=1200,3000 "file://$WORK/browse/index.html" >/dev/null 2>&1
  expect_exit 0 "the page renders with visible figures" -- $PY - "$WORK/shot.png" <<'PYEOF'
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
pos, idat, ihdr = 8, b"", None
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IHDR": ihdr = struct.unpack(">IIBBBBB", body)
    if kind == b"IDAT": idat += body
    pos += 12 + n
w, h, depth, colour = ihdr[:4]
assert depth == 8 and colour in (2, 6), ihdr
bpp = 3 if colour == 2 else 4
raw, stride = zlib.decompress(idat), w * bpp
prev, colours, nonwhite = bytearray(stride), set(), 0
for y in range(h):
    f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
    for i in range(stride):
        a = line[i - bpp] if i >= bpp else 0
        b, c = prev[i], prev[i - bpp] if i >= bpp else 0
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    if y % 4 == 0:
        for x in range(0, w, 4):
            px = bytes(line[x * bpp:x * bpp + 3])
            colours.add(px)
            nonwhite += px != b"\xff\xff\xff"
    prev = line
assert len(colours) > 20, "only %d colours: a blank page" % len(colours)
assert nonwhite > 0.01 * (w // 4) * (h // 4), "almost nothing drawn (%d pixels)" % nonwhite
PYEOF
else
  echo "skip: $CHROMIUM not installed; the headless-browser rendering check did not run"
fi

# --- --hatonen2007 without inputs: the paper's eq. 20 poles and Table 1 beside the plant's -----
expect_exit 0 "report --hatonen2007 alone" -- "$VIBISO" -q report --hatonen2007 --no-pdf -o hat
expect_exit 0 "hatonen-eq20: z_1 = 0 and z_5 = 0.5878 + 0.8090i at b = 0.2963, b lambda_1 = 180" -- $PY - hat/tables <<'PYEOF'
import csv, sys
rows = {r[0]: r[1:] for r in csv.reader(open(sys.argv[1] + "/hatonen-eq20.csv"))}
v = lambda k: float(rows[k][1])
assert abs(v("Re z_1")) < 1e-3 and abs(v("Im z_1")) < 1e-3, rows
assert abs(v("Re z_5 (lambda_5 = 0.004)") - 0.5878) < 1e-3 and abs(v("Im z_5") - 0.8090) < 1e-3, rows
assert abs(v("b lambda_1 (eq. 8 at 60 Hz needs < 2)") - 180) < 0.1, rows
t = list(csv.reader(open(sys.argv[1] + "/hatonen-table1.csv")))[1:]
assert [r[0] for r in t] == ["l_%d" % i for i in range(1, 7)] and float(t[4][1]) == 0.004, t
assert all(abs(float(r[3])) < 0.05 for r in t), t  # the plant within 5 % of each
PYEOF

finish
