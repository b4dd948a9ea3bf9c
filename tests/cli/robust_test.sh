#!/usr/bin/env bash
# End-to-end test of issue 20 items 5 and 7 on uqp-120hz (PRBS on the struts, a 120 Hz tone):
# identify's frequency-domain estimate at the fitted tone against the log's true plant within its
# standard error, with the time-domain model beside it; synthesize fdcb's robust-convergence
# verdict, and the replay on the true plant confirming its boundary on both sides: a deliberate
# model delay at about 0.8 and 1.2 times the boundary the verdict gives (converges / diverges),
# and a deliberate model scale inside and outside the gain margin; --plant fd; the /robust and
# /frequency_points groups read by h5py alone; bad input.
#   robust_test.sh VIBISO SRC
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3

expect_exit 0 "simulate uqp-120hz" -- "$VIBISO" -q simulate --scenario uqp-120hz --duration 20 -o "$WORK/log.h5"
expect_exit 0 "identify --json (the fitted tone's frequency-domain estimate)" -- \
  "$VIBISO" --json identify "$WORK/log.h5" --order 20 -o "$WORK/model.h5"
cp "$WORK/out" "$WORK/identify.json"
expect_exit 0 "frequency-domain estimate within its standard error of the true plant" -- \
  $PY - "$WORK/identify.json" "$WORK/model.h5" "$WORK/log.h5" <<'PYEOF'
import sys, json, h5py, numpy as np
j = json.load(open(sys.argv[1]))["frequency_points"]
assert len(j["frequency_hz"]) == 1 and abs(j["frequency_hz"][0] - 120) < 0.05, j
assert j["comparison"][0]["model"] == "disturbance-free ARX", j
with h5py.File(sys.argv[2], "r") as f:
    g = f["frequency_points"]
    fr = g["frequency_hz"][()]
    G = (g["response_real"][()] + 1j * g["response_imag"][()])[0].reshape(6, 6)
    se = g["standard_error"][()][0].reshape(6, 6)
    rel = g["comparison/relative_error"][()]
    assert list(g["comparison"].attrs["models"]) == ["disturbance-free ARX"]
with h5py.File(sys.argv[3], "r") as f:
    p = f["truth/plant"]
    A, B, C, D = (p[k][()] for k in "ABCD")
    dt = p.attrs["dt"]
z = np.exp(2j * np.pi * fr[0] * dt)
Gt = C @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B) + D
zn = np.abs(G - Gt) / se
# Complex Gaussian errors of RMS se: P(|z| > 4) = e^-16 per entry; the mean square of the 36
# normalised errors is near 1 unless se is misstated (its sampling spread is about +-0.25).
assert zn.max() < 4, zn.max()
assert 0.4 < np.mean(zn**2) < 2.5, np.mean(zn**2)
rel_fd = np.linalg.norm(G - Gt) / np.linalg.norm(Gt)
assert rel_fd < 0.02, rel_fd
# The ARX's distance from the estimate, as stored, is its distance from the truth to within it.
assert abs(rel[0, 0] - json.load(open(sys.argv[1]))["frequency_points"]["comparison"][0]["relative_error"][0]) < 1e-12
print("fd vs truth %.3f %%, mean z^2 %.2f, ARX vs fd %.3f %%" % (100 * rel_fd, np.mean(zn**2), 100 * rel[0, 0]))
PYEOF

# --- the verdict and its boundary ---------------------------------------------------------------
expect_exit 0 "synthesize fdcb --json: robust, with the phase law's margins" -- \
  "$VIBISO" --json synthesize "$WORK/model.h5" --method fdcb -o "$WORK/ff.h5"
cp "$WORK/out" "$WORK/syn.json"
expect_exit 0 "verdict keys and margins" -- $PY - "$WORK/syn.json" <<'PYEOF'
import sys, json, math
j = json.load(open(sys.argv[1]))
(r,) = j["robust"]
assert r["robust_verdict"] == "robust" and r["hatonen_condition"], r
assert len(r["directions"]) == 6
for d in r["directions"]:
    assert d["robust_verdict"] == "robust"
    assert abs(d["robust_phase_margin_deg"] - math.degrees(math.acos(0.25))) < 1e-6, d
    assert abs(d["robust_gain_margin_pct"] - 300) < 1e-6, d
    assert abs(d["measured_error_phase_deg"]) < 2 and abs(d["measured_error_gain_pct"]) < 3, d
PYEOF
# The boundary delay: the smallest phase margin left after the measured phase error, over the
# directions, divided by the phase one sample of delay adds at the controlled frequency.
read -r d_in d_out d_star < <($PY - "$WORK/syn.json" <<'PYEOF'
import sys, json
j = json.load(open(sys.argv[1]))
(r,) = j["robust"]
left = min(d["robust_phase_margin_deg"] - d["measured_error_phase_deg"] for d in r["directions"])
star = left / (360.0 * r["frequency_hz"] / 2000.0)
print(round(0.8 * star), round(1.2 * star), star)
PYEOF
)
expect_exit 0 "boundary delay $d_star samples: $d_in inside, $d_out outside" -- \
  $PY -c "assert $d_in < $d_star < $d_out and $d_in > 0"
for case in "in --model-delay $d_in" "out --model-delay $d_out" "in --model-scale 0.3" "out --model-scale 0.2"; do
  set -- $case
  side=$1; shift
  name="$1$2"
  expect_exit 0 "synthesize fdcb $*" -- \
    "$VIBISO" --json synthesize "$WORK/model.h5" --method fdcb "$@" -o "$WORK/ff_$name.h5"
  cp "$WORK/out" "$WORK/syn_$name.json"
  expect_exit 0 "replay fdcb $*" -- \
    "$VIBISO" --json replay --model "$WORK/model.h5" --ff "$WORK/ff_$name.h5" --log "$WORK/log.h5" \
    --allow-divergence -o "$WORK/rep_$name.h5"
  cp "$WORK/out" "$WORK/rep_$name.json"
  expect_exit 0 "$* ($side): the verdict and the replay agree" -- \
    $PY - "$side" "$WORK/syn_$name.json" "$WORK/rep_$name.json" <<'PYEOF'
import sys, json, numpy as np
side = sys.argv[1]
(r,) = json.load(open(sys.argv[2]))["robust"]
rep = json.load(open(sys.argv[3]))["repetitions"]
e = np.array(rep["error_rms"]) / np.array(rep["uncontrolled_rms"])
want = "robust" if side == "in" else "not robust"
assert all(d["robust_verdict"] == want for d in r["directions"]), r
if side == "in":
    # Converges: down 20 dB by repetition 40 (0.909 per repetition at the delay: 24 repetitions).
    assert 20 * np.log10(e[40]) < -20, e[:41]
else:
    # Diverges: up 6 dB within 10 repetitions (1.09 or more per repetition: 0.75 dB each).
    assert 20 * np.log10(e[:11].max()) > 6, e[:11]
# The contraction the verdict gives against the replay's error ratio per repetition over
# repetitions 2..5: after the first update's transient from rest, before the sensor noise or the
# divergence guard (at 1.5 per repetition it acts from repetition 6). The measured window also
# holds the plant's transient after each update, proportional to the step |lambda u| E rather
# than to the residual |1 - lambda u| E: with --model-scale 0.3 (lambda u = 1.67, contraction
# 0.67) it raises the ratio by about 0.08, hence the tolerance.
c = np.mean([d["measured_contraction"] for d in r["directions"]])
rate = (e[5] / e[2]) ** (1 / 3)
assert abs(rate - c) < 0.1, (rate, c)
print(side, "predicted %.3f, replay %.3f" % (c, rate))
PYEOF
done
# Outside the boundary the replay's divergence guard stops it (exit 4) without --allow-divergence.
expect_exit 4 "replay outside the boundary diverges" -- \
  "$VIBISO" -q replay --model "$WORK/model.h5" --ff "$WORK/ff_--model-delay$d_out.h5" --log "$WORK/log.h5" -o "$WORK/rep_div.h5"
expect_no_file "$WORK/rep_div.h5" "diverged replay leaves no file"

# --- --plant fd ------------------------------------------------------------------------------------
expect_exit 0 "synthesize fdcb --plant fd" -- \
  "$VIBISO" --json synthesize "$WORK/model.h5" --method fdcb --plant fd -o "$WORK/ff_fd.h5"
cp "$WORK/out" "$WORK/syn_fd.json"
expect_exit 0 "plant source is the frequency-domain estimate" -- $PY -c "
import json
j = json.load(open('$WORK/syn_fd.json'))
assert j['plant_source'].startswith('frequency-domain estimate'), j['plant_source']
assert j['robust'][0]['robust_verdict'] == 'robust'
"
expect_exit 0 "replay fdcb --plant fd" -- \
  "$VIBISO" --json replay --model "$WORK/model.h5" --ff "$WORK/ff_fd.h5" --log "$WORK/log.h5" -o "$WORK/rep_fd.h5"
cp "$WORK/out" "$WORK/rep_fd.json"
expect_exit 0 "fdcb on the frequency-domain estimate cancels the tone by 40 dB" -- $PY -c "
import json
r = json.load(open('$WORK/rep_fd.json'))['repetitions']
assert min(r['final_tone_attenuation_db']) > 40, r['final_tone_attenuation_db']
"
expect_exit 0 "/robust and /frequency_points read by h5py alone" -- $PY - "$WORK/ff_--model-delay$d_out.h5" <<'PYEOF'
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    g = f["robust"]
    assert g["robust_verdict"][()].tolist() == [2.0], g["robust_verdict"][()]
    u = g["measured_error_real"][()] + 1j * g["measured_error_imag"][()]
    lam = g["loop_gain_real"][()] + 1j * g["loop_gain_imag"][()]
    assert np.allclose(np.abs(1 - lam * u), g["measured_contraction"][()])
    assert np.all(g["measured_contraction"][()] > 1)
PYEOF

# --- bad input ---------------------------------------------------------------------------------------
expect_exit 2 "adjoint --plant fd is refused" -- \
  "$VIBISO" synthesize "$WORK/model.h5" --method adjoint --period 400 --plant fd -o "$WORK/bad.h5"
expect_err_line "--plant fd: .*fdcb" "adjoint --plant fd names the option"
expect_no_file "$WORK/bad.h5" "refused adjoint leaves no file"
expect_exit 3 "fdcb --plant fd at a frequency not estimated" -- \
  "$VIBISO" synthesize "$WORK/model.h5" --method fdcb --plant fd --frequencies 100 -o "$WORK/bad.h5"
expect_err_line "frequency_points holds .* not 100 Hz" "the missing frequency is named"
expect_exit 2 "identify --frequencies above fs / 2" -- \
  "$VIBISO" identify "$WORK/log.h5" --order 20 --frequencies 1200 -o "$WORK/bad.h5"
expect_err_line "1200 Hz is outside" "identify names the frequency"
expect_no_file "$WORK/bad.h5" "refused identify leaves no file"
finish
