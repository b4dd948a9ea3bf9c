#!/usr/bin/env bash
# End-to-end test of the batch methods of `vibiso synthesize` / `vibiso replay`: the
# frequency-domain clear box on uqp-five-tones (five tones cancelled by repetition 10, measured
# per-direction contraction beside the predicted one; the limited-authority study: QP keeps the
# command within u_max and leaves less worst-case disturbance than yes/no) and adjoint
# repetitive control on naval-mount-60hz (Table 1's eigenvalue spread, the prediction met by the
# replay); the files read by h5py alone (docs/hdf5-schema.md sections 4 and 5); bad input.
#   batch_test.sh VIBISO SRC
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3

expect_exit 0 "simulate uqp-five-tones" -- "$VIBISO" -q simulate --scenario uqp-five-tones --duration 12 -o "$WORK/five.h5"
expect_exit 0 "identify the five tones" -- \
  "$VIBISO" -q identify "$WORK/five.h5" --order 80 --damping-threshold auto -o "$WORK/five_model.h5"
before=$(sha256sum "$WORK/five.h5" "$WORK/five_model.h5")

# --- frequency-domain clear box, full authority -------------------------------------------------
expect_exit 0 "synthesize fdcb --json" -- \
  "$VIBISO" --json synthesize "$WORK/five_model.h5" --method fdcb -o "$WORK/fdcb.h5"
cp "$WORK/out" "$WORK/fdcb_syn.json"
expect_exit 0 "fdcb design: five identified tones, whole-period batch, contraction 0.5" -- $PY -c "
import json
j = json.load(open('$WORK/fdcb_syn.json'))
f = j['frequencies_hz']
assert len(f) == 5 and all(abs(a - b) < 0.01 for a, b in zip(f, [60, 75, 95, 120, 150])), f
assert j['batch'] == 400 and j['law'] == 'phase', j
for p in j['prediction']:
    assert abs(p['spectral_radius'] - 0.5) < 1e-9 and p['repetitions_to_20db'] == [4] * 6, p
"
expect_exit 0 "replay fdcb --json" -- \
  "$VIBISO" --json replay --model "$WORK/five_model.h5" --ff "$WORK/fdcb.h5" --log "$WORK/five.h5" -o "$WORK/fdcb_rep.h5"
cp "$WORK/out" "$WORK/fdcb_rep.json"
expect_exit 0 "fdcb: every tone cancelled by repetition 10, decay as predicted" -- $PY - "$WORK/fdcb_rep.json" "$WORK/fdcb_rep.h5" <<'PYEOF'
import sys, json, h5py, numpy as np
j = json.load(open(sys.argv[1]))
r = j["repetitions"]
rms = np.array(r["error_rms"]); rms0 = np.array(r["uncontrolled_rms"])
# By repetition 10 the error is down 40 dB (the sensor noise is ~46 dB below the tones).
assert 20 * np.log10(rms[10] / rms0[10]) < -40, rms[:12] / rms0[:12]
assert min(r["final_tone_attenuation_db"]) > 50, r["final_tone_attenuation_db"]
# The fit of each direction sees only the ~7 repetitions before the error meets the sensor noise
# (46 dB down), so single directions scatter by up to ~0.15; their mean is within 0.03.
allm = []
for d in j["directions"]:
    m = np.array(d["measured_contraction"], dtype=float)
    assert np.all(np.abs(m - 0.5) < 0.15), (d["frequency_hz"], m)
    allm += list(m)
assert abs(np.mean(allm) - 0.5) < 0.03, allm
with h5py.File(sys.argv[2], "r") as f:
    g = f["repetitions"]
    assert g.attrs["repetition_samples"] == 600, g.attrs["repetition_samples"]
    assert np.allclose(g["error_rms"][()], rms)
    assert f["directions/0/magnitude"].shape[1] == 6
PYEOF
expect_exit 0 "feedforward file of fdcb read by h5py alone" -- $PY - "$WORK/fdcb.h5" <<'PYEOF'
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    assert f.attrs["method"] == "fdcb"
    g = f["fdcb"]
    assert g.attrs["batch"] == 400 and g.attrs["settle"] == 200 and g.attrs["law"] == "phase"
    G = g["plant_response_real"][()] + 1j * g["plant_response_imag"][()]
    assert G.shape == (5, 36)
    p = f["prediction"]
    W = (p["directions_real"][()] + 1j * p["directions_imag"][()])[0].reshape(6, 6)
    Wi = (p["coordinates_real"][()] + 1j * p["coordinates_imag"][()])[0].reshape(6, 6)
    assert np.allclose(Wi @ W, np.eye(6), atol=1e-8)
PYEOF

# --- limited authority: none / yes-no / QP at u_max = 0.35 V (full cancellation needs ~0.7) -----
for a in yesno qp; do
  expect_exit 0 "synthesize fdcb --allocation $a" -- \
    "$VIBISO" -q synthesize "$WORK/five_model.h5" --method fdcb --allocation $a --u-max 0.35 -o "$WORK/fdcb_$a.h5"
  expect_exit 0 "replay fdcb --allocation $a" -- \
    "$VIBISO" -q replay --model "$WORK/five_model.h5" --ff "$WORK/fdcb_$a.h5" --log "$WORK/five.h5" --saturation 0.35 -o "$WORK/rep_$a.h5"
done
expect_exit 0 "QP keeps the command within u_max and leaves less worst-case disturbance" -- \
  $PY - "$WORK/rep_yesno.h5" "$WORK/rep_qp.h5" <<'PYEOF'
import sys, h5py, numpy as np
def worst_case(path):
    with h5py.File(path, "r") as f:
        y, u, fs = f["y"][()], f["u_command"][()], f.attrs["sample_rate_hz"]
    seg = slice(-4000, None)
    t = np.arange(y.shape[0])[seg] / fs
    F = [60, 75, 95, 120, 150]
    B = np.column_stack([np.cos(2 * np.pi * x * t) for x in F] + [np.sin(2 * np.pi * x * t) for x in F] + [np.ones_like(t)])
    c = np.linalg.lstsq(B, y[seg], rcond=None)[0]
    amp = np.hypot(c[:5], c[5:10])                 # tone x sensor amplitudes
    return np.linalg.norm(amp.sum(axis=0)), np.abs(u[seg]).max()   # |D beta|, peak command
wy, uy = worst_case(sys.argv[1])
wq, uq = worst_case(sys.argv[2])
assert uq <= 0.35 * (1 + 1e-6) and uy <= 0.35 * (1 + 1e-6), (uy, uq)
assert wq < 0.95 * wy, (wq, wy)
print(f"worst-case residual: yes/no {wy:.3e} V, QP {wq:.3e} V; peak command {uy:.3f} / {uq:.3f} V")
PYEOF

# --- adjoint repetitive control on the naval mount --------------------------------------------
expect_exit 0 "simulate naval-mount-60hz" -- "$VIBISO" -q simulate --scenario naval-mount-60hz --duration 12 -o "$WORK/naval.h5"
expect_exit 0 "identify the naval mount" -- \
  "$VIBISO" -q identify "$WORK/naval.h5" --order 30 --damping-threshold auto -o "$WORK/naval_model.h5"
# The default period fs / f0 = 40 samples (J = 40 taps) cuts the 60 Hz resonance's ringing: the
# FIR's response there is 66 % off the true plant's (12 % of its impulse-response energy lies
# beyond tap 40), which needs 369 taps to come within 2 % (computed from the log's /truth/plant
# Markov parameters as ResponseCoverOfFirstTaps does; the hand-tuned plant before the fit to
# Table 1 was 64 % off and needed 332).
expect_exit 0 "synthesize adjoint at the default period" -- \
  "$VIBISO" --json synthesize "$WORK/naval_model.h5" --method adjoint --frequencies 60 -o "$WORK/adjoint40.h5"
cp "$WORK/out" "$WORK/adj40.json"
expect_exit 0 "the cut-short note: 50-75 % off at 60 Hz, a period of whole 40-sample periods near 369 taps" -- $PY -c "
import json, re
notes = json.load(open('$WORK/adj40.json'))['notes']
cut = [n for n in notes if n.startswith('plant FIR cut short: at 60 Hz its 40 taps')]
assert cut, notes
m = re.search(r'response (\d+) % off.*--period (\d+) --plant-taps (\d+) it comes within 2 %', cut[0])
off, period, taps = (int(x) for x in m.groups())
assert 50 <= off <= 75 and period % 40 == 0 and taps <= period < taps + 40, cut[0]
assert 0.95 * 369 <= taps <= 1.05 * 369, cut[0]  # the model gives 355
"
expect_exit 0 "synthesize adjoint --json" -- \
  "$VIBISO" --json synthesize "$WORK/naval_model.h5" --method adjoint --frequencies 60,120,180 \
  --period 400 --adjoint-gain 8e-5 -o "$WORK/adjoint.h5"
cp "$WORK/out" "$WORK/adj_syn.json"
expect_exit 0 "adjoint: the model's eigenvalues of G G^H at 60 Hz match Table 1 (sorted) within 15 %" -- $PY -c "
import json
j = json.load(open('$WORK/adj_syn.json'))
assert j['period'] == 400 and j['taps'] == 400 and j['proposition1']['gain_bound'] > 8e-5, j
assert not [n for n in j['notes'] if 'cut short' in n], j['notes']
lam = sorted(j['prediction'][0]['plant_eigenvalues'], reverse=True)
# The plant is fitted to Table 1 within 1 % (tests/plant/naval_mount_test.cc); the identified
# model's 400-tap FIR is 10 % low on lambda_1 (546 on the 20 s log: identification error, 6 % in
# the response at 60 Hz, and the taps' truncation) and within 3 % on the others.
table1 = [607.455, 56.669, 3.351, 0.600, 0.098, 0.004]
assert all(abs(l / t - 1) < 0.15 for l, t in zip(lam, table1)), lam
r20 = j['prediction'][0]['repetitions_to_20db']
assert min(x for x in r20 if x) < 100 and (None in r20 or max(r20) > 1e5), r20
"
expect_exit 0 "replay adjoint --json" -- \
  "$VIBISO" --json replay --model "$WORK/naval_model.h5" --ff "$WORK/adjoint.h5" --log "$WORK/naval.h5" -o "$WORK/adj_rep.h5"
cp "$WORK/out" "$WORK/adj_rep.json"
expect_exit 0 "adjoint: the fast directions decay as predicted" -- $PY -c "
import json
j = json.load(open('$WORK/adj_rep.json'))
d = j['directions'][0]
p, m = d['predicted_contraction'], d['measured_contraction']
# The two fastest directions (last two) within 0.5 % of the prediction.
for i in (-1, -2):
    assert m[i] is not None and abs(m[i] - p[i]) < 0.005, (p, m)
"
expect_exit 0 "the study's model (clear box, order 30) within 10 % of the true plant at 60, 120, 180 Hz" -- \
  $PY - "$WORK/naval_model.h5" "$WORK/naval.h5" <<'PYEOF'
import sys, h5py, numpy as np
m, l = h5py.File(sys.argv[1], 'r'), h5py.File(sys.argv[2], 'r')
df = m['clearbox/disturbance_free']
al, be, dt = df['alpha'][()], df['beta'][()], df.attrs['dt']
q = al.shape[0]; p = al.shape[1] // q; nu = be.shape[1] // p
A, B, C, D = (l['truth/plant'][k][()] for k in 'ABCD')
for f in (60.0, 120.0, 180.0):
    z = np.exp(2j * np.pi * f * dt)
    a = np.eye(q) - sum(al[:, (i - 1) * q:i * q] * z ** -i for i in range(1, p + 1))
    b = sum(be[:, (i - 1) * nu:i * nu] * z ** -i for i in range(1, p + 1))
    gm = np.linalg.solve(a, b)
    gt = C @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B) + D
    err = np.linalg.norm(gm - gt, 2) / np.linalg.norm(gt, 2)
    # Measured on this 12 s log: 6.2 %, 1.1 %, 0.5 % (order 36 would give 1.1 % at 60 Hz).
    assert err < 0.10, (f, err)
PYEOF
# Every direction, predicted against measured (directions in the JSON's order, slowest first). On
# the true plant the slower directions at 60 Hz decay faster than predicted (direction 4, lambda
# 3.4, by about 2x in 1 - mu): the prediction is the model's
# G G*, the replay applies b G_model* to the true plant, and the model's directions are not the
# plant's, so each measured coordinate carries part of the faster directions' decay. Replayed
# against the model itself (--plant model) that error is gone and every direction the record
# resolves decays as predicted. Resolved: a predicted decay over the record's 71 fitted periods
# of at least 1 % (below it the fit's own error, up to 5e-5 per period here, is of the order of
# 1 - mu itself: directions 1-3 at 60 Hz, 1-2 at 120 Hz, 1-3 at 180 Hz).
expect_exit 0 "replay adjoint against its own model" -- \
  "$VIBISO" --json replay --model "$WORK/naval_model.h5" --ff "$WORK/adjoint.h5" --log "$WORK/naval.h5" --plant model -o "$WORK/adj_rep_model.h5"
cp "$WORK/out" "$WORK/adj_rep_model.json"
expect_exit 0 "adjoint: every resolved direction decays as predicted without model error" -- $PY - "$WORK/adj_rep_model.json" "$WORK/adj_rep.json" <<'PYEOF'
import json, sys
model, truth = (json.load(open(a)) for a in sys.argv[1:3])
# Relative tolerance on 1 - mu for resolved directions: measured worst 3 % (60 Hz direction 4:
# 2.7 %; 120 Hz direction 5: 2.4 %). One exception: direction 5 at 180 Hz (lambda 22) is 32 % slower than
# predicted on the model as on the true plant, so not model error; its coordinate starts at a
# tenth of direction 6's and does not decay geometrically (not explained yet, issue 20).
REL_TOL, EXCEPTIONS, RESOLUTION = 0.10, {(180.0, 5): 0.4}, 5e-5
checked = 0
for d in model['directions']:
    f, n = d['frequency_hz'], len(d['magnitude']) - 1
    for i, (p, m) in enumerate(zip(d['predicted_contraction'], d['measured_contraction'])):
        assert m is not None, (f, i + 1, d)
        if 1 - p ** n >= 0.01:
            tol = EXCEPTIONS.get((f, i + 1), REL_TOL)
            assert abs((1 - m) - (1 - p)) <= tol * (1 - p), (f, i + 1, p, m)
            checked += 1
        else:
            assert abs(m - p) <= RESOLUTION, (f, i + 1, p, m)
assert checked >= 9, checked
# On the true plant, direction 4 at 60 Hz (resolved) is off by more than the tolerance: the
# model error, which the replay against the model removes.
t4 = truth['directions'][0]
p4, m4 = t4['predicted_contraction'][3], t4['measured_contraction'][3]
assert abs((1 - m4) - (1 - p4)) > 0.3 * (1 - p4), (p4, m4)
PYEOF
expect_exit 0 "the faster variant: svd law, every direction -20 dB within 6 repetitions" -- \
  "$VIBISO" -q synthesize "$WORK/naval_model.h5" --method fdcb --law svd --frequencies 60,120,180 --model-scale 1.2 -o "$WORK/svd.h5"
expect_exit 0 "replay svd --json" -- \
  "$VIBISO" --json replay --model "$WORK/naval_model.h5" --ff "$WORK/svd.h5" --log "$WORK/naval.h5" -o "$WORK/svd_rep.h5"
cp "$WORK/out" "$WORK/svd_rep.json"
expect_exit 0 "svd law with a 20 % model error: every direction contracts by ~1 - 0.5/1.2" -- $PY -c "
import json
j = json.load(open('$WORK/svd_rep.json'))
# Over the first two controlled updates (repetitions 1 -> 3): measured 0.52-0.63 against
# 1 - 0.5 / 1.2 = 0.583. Below -20 dB the decay slows (the fit over the whole record gives
# 0.67-0.85 on the plant fitted to Table 1; with an order-36 model too, so not the 60 Hz model
# error): each direction still falls 20 dB within 6 repetitions.
for d in j['directions']:
    mag = d['magnitude']
    for i in range(len(mag[0])):
        c = (mag[3][i] / mag[1][i]) ** 0.5
        assert abs(c - (1 - 0.5 / 1.2)) < 0.1, (d['frequency_hz'], i + 1, c)
    assert all(r is not None and r <= 6 for r in d['observed_repetitions_to_20db']), d
"

# --- bad input --------------------------------------------------------------------------------
expect_exit 2 "fdcb --allocation qp without --u-max" -- \
  "$VIBISO" synthesize "$WORK/five_model.h5" --method fdcb --allocation qp -o "$WORK/bad.h5"
expect_err_line "u-max" "one line naming u-max"
expect_no_file "$WORK/bad.h5" "no output after a usage error"
expect_exit 2 "fdcb --learning-gain 1.5" -- \
  "$VIBISO" synthesize "$WORK/five_model.h5" --method fdcb --learning-gain 1.5 -o "$WORK/bad.h5"
expect_err_line "gain" "one line naming gain"
expect_exit 2 "fdcb --law nonsense" -- \
  "$VIBISO" synthesize "$WORK/five_model.h5" --method fdcb --law nonsense -o "$WORK/bad.h5"
expect_err_line "--law" "one line naming --law"
expect_exit 2 "adjoint with a gain that diverges" -- \
  "$VIBISO" synthesize "$WORK/naval_model.h5" --method adjoint --frequencies 60,120,180 --period 400 --adjoint-gain 0.01 -o "$WORK/bad.h5"
expect_err_line "diverges" "one line naming diverges"
expect_no_file "$WORK/bad.h5" "no output after a usage error"
expect_exit 2 "adjoint with more taps than the period" -- \
  "$VIBISO" synthesize "$WORK/naval_model.h5" --method adjoint --frequencies 60 --period 40 --plant-taps 41 -o "$WORK/bad.h5"
expect_err_line "plant-taps" "one line naming plant-taps"
expect_exit 2 "adjoint at a frequency without a whole period" -- \
  "$VIBISO" synthesize "$WORK/naval_model.h5" --method adjoint --frequencies 61.3 -o "$WORK/bad.h5"
expect_err_line "period" "one line naming period"
expect_exit 0 "inputs untouched" -- bash -c "[[ \"\$(sha256sum '$WORK/five.h5' '$WORK/five_model.h5')\" == '$before' ]]"
finish
