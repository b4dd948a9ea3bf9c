#!/usr/bin/env bash
# End-to-end test of `vibiso export controller`: designs synthesised from a short uqp-120hz study
# (sincos without tracking, basis, melms with and without --error-band, fdcb, causal adjoint) and an lqff design exported as JSON (documented keys, provenance,
# cost) and as C99 that compiles with the system C compiler under -std=c99 -Wall -Wextra -Werror
# -pedantic; the refusals (unknown format, unsupported method or option, bad --name, output =
# input) are one line and leave nothing behind.
#   export_controller_test.sh VIBISO SRC CC
source "$(dirname "$0")/lib.sh" "$@"
CC_BIN="${3:-cc}"
PY=/usr/bin/python3

expect_exit 0 "simulate uqp-120hz" -- "$VIBISO" -q simulate --scenario uqp-120hz --duration 4 -o "$WORK/log.h5"
expect_exit 0 "identify" -- "$VIBISO" -q identify "$WORK/log.h5" --order 20 -o "$WORK/model.h5"
expect_exit 0 "synthesize sincos --no-tracking" -- \
  "$VIBISO" -q synthesize "$WORK/model.h5" --method sincos --no-tracking -o "$WORK/sincos.h5"
expect_exit 0 "synthesize sincos (tracking)" -- \
  "$VIBISO" -q synthesize "$WORK/model.h5" --method sincos -o "$WORK/sincos_track.h5"
expect_exit 0 "synthesize basis" -- "$VIBISO" -q synthesize "$WORK/model.h5" --method basis -o "$WORK/basis.h5"
expect_exit 0 "synthesize melms" -- \
  "$VIBISO" -q synthesize "$WORK/model.h5" --method melms --log "$WORK/log.h5" -o "$WORK/melms.h5"
expect_exit 0 "synthesize melms --error-band" -- "$VIBISO" -q synthesize "$WORK/model.h5" --method melms \
  --error-band 80:180 --log "$WORK/log.h5" -o "$WORK/melms_band.h5"
expect_exit 0 "synthesize fdcb" -- "$VIBISO" -q synthesize "$WORK/model.h5" --method fdcb -o "$WORK/fdcb.h5"
expect_exit 0 "synthesize adjoint" -- "$VIBISO" -q synthesize "$WORK/model.h5" --method adjoint --period 50 -o "$WORK/adjoint.h5"
expect_exit 0 "lqff sdof" -- "$VIBISO" -q lqff --plant-model sdof --paper-units --w11 1 --w22 1 --w3 1 \
  --derivatives 2 -o "$WORK/lqff.h5"
before=$(sha256sum "$WORK"/*.h5)

# --- JSON ---------------------------------------------------------------------------------------
for m in sincos basis melms melms_band fdcb adjoint lqff sincos_track; do
  expect_exit 0 "export $m as json" -- "$VIBISO" -q export controller "$WORK/$m.h5" --format json \
    -o "$WORK/$m.json"
done
expect_exit 0 "JSON keys, units, provenance and cost" -- $PY - "$WORK" <<'PYEOF'
import hashlib, json, sys
w = sys.argv[1]
for m in ["sincos", "basis", "melms", "fdcb", "adjoint", "lqff"]:
    method = m
    j = json.load(open(f"{w}/{m}.json"))
    assert j["method"] == method, j["method"]
    for k in ["schema", "sample_rate_hz", "actuators", "sensors", "references", "design", "predictions",
              "provenance", "cost"]:
        assert k in j, (m, k)
    assert j["schema"]["design_schema"] == "vibiso.ff"
    assert j["sample_rate_hz"] > 0
    assert all("unit" in c for c in j["actuators"] + j["sensors"])
    sha = hashlib.sha256(open(f"{w}/{m}.h5", "rb").read()).hexdigest()
    assert j["provenance"]["source_sha256"] == sha
    assert "synthesize" in j["provenance"]["command_line"] or m == "lqff"
    assert j["cost"]["per_sample"]["multiply_adds"] > 0
    assert "options" in j["design"]
d = json.load(open(f"{w}/sincos.json"))["design"]
assert d["options"]["track"] is False
beta = d["disturbance_free_arx"]["beta"][0]
assert beta["rows"] == len(beta["data"]) == 6 and "unit" in beta
assert json.load(open(f"{w}/melms.json"))["references"][0]["name"]
f = json.load(open(f"{w}/fdcb.json"))
assert f["design"]["plant_response"][0]["real"] and f["cost"]["repetition_samples"] > 0
assert json.load(open(f"{w}/sincos_track.json"))["cost"] is None  # no C export for tracking
band = json.load(open(f"{w}/melms_band.json"))  # the error weighting exports, and costs more
assert band["design"]["options"]["error_band_high_hz"] == 180.0, band["design"]["options"]
assert band["cost"]["per_sample"]["multiply_adds"] > \
    json.load(open(f"{w}/melms.json"))["cost"]["per_sample"]["multiply_adds"]
lq = json.load(open(f"{w}/lqff.json"))["design"]
assert lq["controller"]["K"]["cols"] == len(lq["states"]) and len(lq["controller"]["g"]) == 3
PYEOF

# --- C ------------------------------------------------------------------------------------------
cat > "$WORK/main.c" <<'CEOF'
#include <math.h>
#include <stdio.h>
#include CTRL_HEADER
int main(void) {
  static CTRL_STATE s;
  CTRL_REAL x[8] = {0}, y[8] = {0}, u[8] = {0};
  int k, i;
  CTRL_INIT(&s);
  for (k = 0; k < 4000; ++k) {
    x[0] = (CTRL_REAL)sin(0.377 * k);
    CTRL_COMMAND(&s, x, u);
    for (i = 0; i < 8; ++i) y[i] = (CTRL_REAL)(0.1 * cos(0.377 * k + i));
    CTRL_OBSERVE(&s, y, u);
  }
  printf("ok\n");
  return 0;
}
CEOF
for m in sincos basis melms melms_band fdcb adjoint lqff; do
  for prec in double float; do
    expect_exit 0 "export $m as C ($prec)" -- "$VIBISO" --json export controller "$WORK/$m.h5" \
      --format c --precision $prec --name ctrl_$m -o "$WORK/c_${m}_$prec"
    cp "$WORK/out" "$WORK/c_${m}_$prec.summary"
    expect_exit 0 "C of $m ($prec) compiles with -std=c99 -Wall -Wextra -Werror -pedantic" -- \
      "$CC_BIN" -std=c99 -Wall -Wextra -Werror -pedantic -O2 -I"$WORK" \
      "-DCTRL_HEADER=\"c_${m}_$prec.h\"" -DCTRL_STATE=ctrl_${m}_state -DCTRL_REAL=ctrl_${m}_real \
      -DCTRL_INIT=ctrl_${m}_init -DCTRL_COMMAND=ctrl_${m}_command -DCTRL_OBSERVE=ctrl_${m}_observe \
      -o "$WORK/run_${m}_$prec" "$WORK/main.c" "$WORK/c_${m}_$prec.c" -lm
    expect_exit 0 "C of $m ($prec) runs" -- "$WORK/run_${m}_$prec"
  done
done
expect_exit 0 "the C uses math.h only and states its cost" -- $PY - "$WORK" <<'PYEOF'
import glob, json, re, sys
w = sys.argv[1]
for src in glob.glob(f"{w}/c_*.c") + glob.glob(f"{w}/c_*.h"):
    text = open(src).read()
    inc = re.findall(r'#include [<"]([^>"]+)[>"]', text)
    assert all(i == "math.h" or i.startswith("c_") for i in inc), (src, inc)
    assert "malloc" not in text and "printf" not in text, src
for s in glob.glob(f"{w}/c_*.summary"):
    j = json.load(open(s))
    assert j["format"] == "c" and len(j["files"]) == 2, j
    h = open(j["files"][0]).read()
    assert f'{j["cost"]["per_sample"]["multiply_adds"]} multiply-adds' in h, s
    assert f'state {j["cost"]["state_bytes"]} bytes' in h, s
PYEOF

# --- errors -------------------------------------------------------------------------------------
expect_exit 2 "unknown format" -- "$VIBISO" export controller "$WORK/sincos.h5" --format xml -o "$WORK/bad"
expect_err_line "--format: expected json or c, got 'xml'" "unknown format message"
expect_no_file "$WORK/bad" "unknown format"
expect_exit 2 "sincos with tracking as C" -- "$VIBISO" export controller "$WORK/sincos_track.h5" \
  --format c -o "$WORK/bad"
expect_err_line "sincos.track: the C export supports fixed frequencies only" "tracking message"
expect_err_line "--no-tracking" "tracking message says what exports"
expect_no_file "$WORK/bad" "tracking"
expect_exit 2 "bad --name" -- "$VIBISO" export controller "$WORK/sincos.h5" --format c --name 9lives -o "$WORK/bad"
expect_err_line "--name: expected a C identifier.*'9lives'" "bad name message"
expect_exit 2 "a -o base name that is no C identifier" -- "$VIBISO" export controller "$WORK/sincos.h5" \
  --format c -o "$WORK/bad-name"
expect_err_line "--name: .*'bad-name' \(the base name of -o; give --name\)" "base name message"
expect_no_file "$WORK/bad" "bad name"
expect_exit 2 "bad --precision" -- "$VIBISO" export controller "$WORK/sincos.h5" --format c \
  --precision half -o "$WORK/bad"
expect_err_line "--precision: expected double or float, got 'half'" "precision message"
expect_exit 5 "output is the input" -- "$VIBISO" export controller "$WORK/sincos.h5" --format json \
  -o "$WORK/sincos.h5"
expect_err_line "sincos.h5" "output is the input message"
expect_exit 3 "a missing design" -- "$VIBISO" export controller "$WORK/none.h5" -o "$WORK/bad.json"
expect_err_line "none.h5" "missing design message"
expect_no_file "$WORK/bad.json" "missing design"
expect_exit 2 "export without a subcommand" -- "$VIBISO" export
[[ "$(sha256sum "$WORK"/*.h5)" == "$before" ]] && pass || fail "an input changed"

finish
