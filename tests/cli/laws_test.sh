#!/usr/bin/env bash
# End-to-end test of the papers' literal laws as options (issue 20, item 4):
#   fdcb --law eq32: Agrawal & Chen 2004, eq. (32) as printed (gamma = 1, g0 = 1 in plant
#     units) on uqp-five-tones. The UQP's geophones give millivolts per strut volt, so every
#     eigenvalue of G is far below 1: no direction is normalised, each contracts by
#     1 - |lambda_i| (0.987-0.998), and the law does not converge within the record (-20 dB
#     needs 178 to ~1300 repetitions; a 12 s log holds 40). The replay's measured contraction
#     of every direction gives the repetitions it needs, which must lie within the range its
#     predicted contraction gives: within 5 % (the identified |lambda| is within ~1 % of the
#     true plant's at these tones, and the fit over 40 repetitions scatters by ~1 %).
#   sincos --tracker arx-modal: the option reaches the design, its JSON and its file.
#   bad input: an unknown --tracker or --law, one line, exit 2.
#   laws_test.sh VIBISO SRC
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3

expect_exit 0 "simulate uqp-five-tones" -- \
  "$VIBISO" -q simulate --scenario uqp-five-tones --duration 12 -o "$WORK/five.h5"
expect_exit 0 "identify the five tones" -- \
  "$VIBISO" -q identify "$WORK/five.h5" --order 80 --damping-threshold auto -o "$WORK/model.h5"

# --- fdcb --law eq32 ------------------------------------------------------------------------------
expect_exit 0 "synthesize fdcb --law eq32 --json" -- \
  "$VIBISO" --json synthesize "$WORK/model.h5" --method fdcb --law eq32 -o "$WORK/eq32.h5"
cp "$WORK/out" "$WORK/eq32_syn.json"
expect_exit 0 "eq32: gamma = g0 = 1; contraction 1 - |lambda_i| in every direction; all slow" -- \
  $PY - "$WORK/eq32_syn.json" "$WORK/eq32.h5" <<'PYEOF'
import sys, json, h5py, numpy as np
j = json.load(open(sys.argv[1]))
assert j["law"] == "eq32" and j["learning_gain"] == 1 and j["magnitude_floor"] == 1, j
with h5py.File(sys.argv[2], "r") as f:
    g = f["fdcb"]
    assert g.attrs["law"] == "eq32"
    G = g["plant_response_real"][()] + 1j * g["plant_response_imag"][()]
for i, p in enumerate(j["prediction"]):
    lam = np.abs(np.linalg.eigvals(G[i].reshape(6, 6)))
    assert lam.max() < 1, lam                       # no eigenvalue reaches g0 = 1 V/V
    want = np.sort(1 - lam)[::-1]
    assert np.allclose(p["contraction"], want, atol=1e-9), (p["contraction"], want)
    assert min(p["repetitions_to_20db"]) > 100, p["repetitions_to_20db"]
    print(f"{p['frequency_hz']:.0f} Hz: |lambda| {lam.min():.4f}-{lam.max():.4f}, repetitions to "
          f"-20 dB {min(p['repetitions_to_20db'])}-{max(p['repetitions_to_20db'])}")
PYEOF
cat "$WORK/out"
expect_exit 0 "replay eq32 --json" -- \
  "$VIBISO" --json replay --model "$WORK/model.h5" --ff "$WORK/eq32.h5" --log "$WORK/five.h5" \
  -o "$WORK/eq32_rep.h5"
cp "$WORK/out" "$WORK/eq32_rep.json"
expect_exit 0 "eq32: measured repetitions per direction within the predicted range; not converged" -- \
  $PY - "$WORK/eq32_rep.json" <<'PYEOF'
import sys, json, numpy as np
j = json.load(open(sys.argv[1]))
worst = 0
for d in j["directions"]:
    pred = np.array(d["predicted_repetitions_to_20db"], dtype=float)
    meas = np.array(d["measured_repetitions_to_20db"], dtype=float)
    assert np.all(np.isfinite(meas)), d["measured_repetitions_to_20db"]
    rel = np.abs(meas - pred) / pred
    assert np.all(rel < 0.05), (d["frequency_hz"], pred, meas)
    worst = max(worst, rel.max())
    # Within the record no direction falls by 20 dB.
    assert all(o is None for o in d["observed_repetitions_to_20db"]), d["observed_repetitions_to_20db"]
r = j["repetitions"]
last = r["error_rms"][-1] / r["uncontrolled_rms"][-1]
assert 20 * np.log10(last) > -20, last
assert min(r["final_tone_attenuation_db"]) < 20, r["final_tone_attenuation_db"]
print(f"eq32: measured repetitions to -20 dB within {100 * worst:.1f} % of the predicted in all "
      f"30 directions; error at the last repetition {20 * np.log10(last):.1f} dB")
PYEOF
cat "$WORK/out"
expect_exit 0 "eq32 with --learning-gain 0.5 notes that it is not the printed law" -- \
  "$VIBISO" --json synthesize "$WORK/model.h5" --method fdcb --law eq32 --learning-gain 0.5 \
  -o "$WORK/eq32_half.h5"
cp "$WORK/out" "$WORK/eq32_half.json"
expect_exit 0 "the note and the gain given" -- $PY -c "
import json
j = json.load(open('$WORK/eq32_half.json'))
assert j['learning_gain'] == 0.5 and j['magnitude_floor'] == 1, j
assert any('not eq. (32) as printed' in n for n in j['notes']), j['notes']
"

# --- sincos --tracker arx-modal ------------------------------------------------------------------
expect_exit 0 "synthesize sincos --tracker arx-modal --json" -- \
  "$VIBISO" --json synthesize "$WORK/model.h5" --method sincos --tracker arx-modal -o "$WORK/sc.h5"
cp "$WORK/out" "$WORK/sc.json"
expect_exit 0 "the tracker is recorded in the JSON and the file" -- \
  $PY - "$WORK/sc.json" "$WORK/sc.h5" <<'PYEOF'
import sys, json, h5py
j = json.load(open(sys.argv[1]))
assert j["tracker"] == "arx-modal", j
with h5py.File(sys.argv[2], "r") as f:
    a = f["clearbox/sincos"].attrs
    assert a["estimator"] == "arx-modal" and a["arx_order"] == 0, dict(a)
PYEOF
expect_exit 0 "replay the ARX modal tracker" -- \
  "$VIBISO" --json replay --model "$WORK/model.h5" --ff "$WORK/sc.h5" --log "$WORK/five.h5" \
  -o "$WORK/sc_rep.h5"
cp "$WORK/out" "$WORK/sc_rep.json"
expect_exit 0 "it keeps the five constant tones: attenuation above 30 dB" -- $PY -c "
import json
j = json.load(open('$WORK/sc_rep.json'))
assert j['status'] == 'ok' and j['attenuation_db'] > 30, (j['status'], j['attenuation_db'])
"

# --- the two trackers in the closed loop on uqp-varying (100 Hz, 40 Hz/s ramp 4-5 s, 140 Hz) ----
# Closed form: the scenario's frequency profile. On the holds eta's tone is ~54 dB above the
# geophone noise and each estimate sees one steady second: both trackers within 1e-3 Hz
# (measured 1e-5 and 2e-4 Hz; 1e-3 Hz turns the phase by 6e-3 rad per second, far inside what
# the RLS absorbs). The window 4-5 s holds the ramp: an estimate inside (100, 140) Hz.
ID="$SRC/pipelines/uqp-varying-frequency/identification.toml"
expect_exit 0 "simulate the identification run" -- \
  "$VIBISO" -q simulate --scenario "$ID" --duration 8 -o "$WORK/id.h5"
expect_exit 0 "identify it" -- "$VIBISO" -q identify "$WORK/id.h5" --config "$ID" -o "$WORK/id_model.h5"
expect_exit 0 "simulate uqp-varying" -- "$VIBISO" -q simulate --scenario uqp-varying -o "$WORK/vary.h5"
for t in periodogram arx-modal; do
  expect_exit 0 "synthesize sincos --tracker $t" -- \
    "$VIBISO" -q synthesize "$WORK/id_model.h5" --method sincos --tracker $t -o "$WORK/sc-$t.h5"
  expect_exit 0 "replay sincos --tracker $t on uqp-varying" -- \
    "$VIBISO" -q replay --model "$WORK/id_model.h5" --ff "$WORK/sc-$t.h5" --log "$WORK/vary.h5" \
    -o "$WORK/vary-$t.h5"
done
expect_exit 0 "both trackers meet the profile on the holds, and land inside the ramp" -- \
  $PY - "$WORK/vary-periodogram.h5" "$WORK/vary-arx-modal.h5" <<'PYEOF'
import sys, h5py, numpy as np
def truth(t): return np.where(t < 4, 100.0, np.where(t < 5, 100 + 40 * (t - 4), 140.0))
for path in sys.argv[1:]:
    with h5py.File(path, "r") as f:
        t = f["controller/time_s"][()]; est = f["controller/tracked"][()][:, 0]
    err = est - truth(t)
    for lo, hi in [(2, 4), (7, 12)]:
        s = (t >= lo) & (t < hi)
        assert np.abs(err[s]).max() < 1e-3, (path, lo, hi, np.abs(err[s]).max())
    ramp = est[(t > 5.0) & (t < 6.0)]
    assert np.all((ramp > 100) & (ramp < 140)), (path, ramp)
    print(f"{path.split('/')[-1]}: hold / late max error {np.abs(err[(t >= 2) & (t < 4)]).max():.1e} / "
          f"{np.abs(err[(t >= 7) & (t < 12)]).max():.1e} Hz, ramp estimate {ramp[0]:.1f} Hz")
PYEOF
cat "$WORK/out"

# --- bad input -----------------------------------------------------------------------------------
expect_exit 2 "unknown --tracker" -- \
  "$VIBISO" synthesize "$WORK/model.h5" --method sincos --tracker music -o "$WORK/bad.h5"
expect_err_line "--tracker.*periodogram or arx-modal" "the --tracker error lists the names"
expect_exit 2 "unknown --law" -- \
  "$VIBISO" synthesize "$WORK/model.h5" --method fdcb --law eq33 -o "$WORK/bad.h5"
expect_err_line "--law.*eq32" "the --law error lists eq32"
expect_no_file "$WORK/bad.h5" "refused designs"
finish
