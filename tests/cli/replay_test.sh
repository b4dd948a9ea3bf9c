#!/usr/bin/env bash
# End-to-end test of `vibiso synthesize` and `vibiso replay`: the three time-domain controllers
# on a short uqp-120hz log, the feedforward and replay files read by h5py alone
# (docs/hdf5-schema.md, sections 4 and 5), the documented --json keys, divergence of a
# wrong-sign LMS model, and bad input (one-line errors, documented exit codes, no output left,
# inputs untouched).
#   replay_test.sh VIBISO SRC
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3

expect_exit 0 "simulate uqp-120hz" -- "$VIBISO" -q simulate --scenario uqp-120hz --duration 6 -o "$WORK/log.h5"
expect_exit 0 "identify clearbox" -- "$VIBISO" -q identify "$WORK/log.h5" --order 20 -o "$WORK/model.h5"
# OKID has no disturbance modes: the 120 Hz tone is a plant mode of its model, just outside the
# unit circle, so the model is refused unless --allow-unstable (the LMS only uses its impulse
# response up to the filter length).
expect_exit 4 "identify okid on a tone-corrupted log" -- "$VIBISO" -q identify "$WORK/log.h5" --method okid --order 20 --plant-order 38 -o "$WORK/okid.h5"
expect_err_line "unstable.*--method clearbox" "unstable okid model explained"
expect_exit 0 "identify okid" -- "$VIBISO" -q identify "$WORK/log.h5" --method okid --order 20 --plant-order 38 --allow-unstable -o "$WORK/okid.h5"
expect_exit 0 "simulate a log without reference" -- \
  "$VIBISO" -q simulate --scenario uqp-120hz --duration 1 --set reference.type=none -o "$WORK/noref.h5"
before=$(sha256sum "$WORK/log.h5" "$WORK/model.h5")

# --- synthesize -------------------------------------------------------------------------------
expect_exit 0 "synthesize melms" -- \
  "$VIBISO" synthesize "$WORK/model.h5" --method melms --log "$WORK/log.h5" -o "$WORK/lms.h5"
grep -q "1/lambda_max" "$WORK/err" && pass || fail "melms summary lacks the step bound: $(head -c 300 "$WORK/err")"
# The UQP's lightest mode rings for ~0.8 s: at 120 Hz the default 64-tap FIR's response is 53 %
# off the true plant's, which needs 2509 taps to come within 2 % (docs/algorithms.md).
cut=$(grep -o 'plant FIR cut short: at 120 Hz .* taps .* give a response [0-9]* % off.*--plant-taps [0-9]* it comes within 2 %' "$WORK/err")
off=$(grep -o 'response [0-9]* % off' <<<"$cut" | grep -o '[0-9]*')
taps=$(grep -o -- '--plant-taps [0-9]*' <<<"$cut" | grep -o '[0-9]*$')
[[ -n $taps && -n $off ]] && ((taps >= 2434 && taps <= 2584 && off >= 45 && off <= 60)) && pass ||
  fail "melms: no cut-short note with 45-60 % off and J' within 3 % of 2509: $(grep -i 'cut short' "$WORK/err")"
expect_exit 0 "synthesize melms with the J' the note gave" -- \
  "$VIBISO" synthesize "$WORK/model.h5" --method melms --log "$WORK/log.h5" --plant-taps "${taps:-2509}" -o "$WORK/lms_long.h5"
grep -q "cut short" "$WORK/err" && fail "still cut short at --plant-taps $taps: $(grep 'cut short' "$WORK/err")" || pass
expect_exit 0 "synthesize sincos --json" -- \
  "$VIBISO" --json synthesize "$WORK/model.h5" --method sincos -o "$WORK/sincos.h5"
cp "$WORK/out" "$WORK/sincos.json"
expect_exit 0 "sincos JSON starts at the identified tone" -- $PY -c "
import json, sys
j = json.load(open('$WORK/sincos.json'))
assert j['method'] == 'sincos' and abs(j['frequencies_hz'][0] - 120) < 0.05, j
"
expect_exit 0 "synthesize basis" -- "$VIBISO" -q synthesize "$WORK/model.h5" --method basis -o "$WORK/basis.h5"
expect_exit 0 "synthesize basis with given delays" -- \
  "$VIBISO" -q synthesize "$WORK/model.h5" --method basis --delays 1,2,4 -o "$WORK/basis124.h5"
expect_exit 0 "synthesize melms from the okid model with --json" -- \
  "$VIBISO" --json synthesize "$WORK/okid.h5" --method melms --log "$WORK/log.h5" -o "$WORK/lms_okid.h5"
cp "$WORK/out" "$WORK/lms_okid.json"
expect_exit 0 "melms JSON has the bound" -- $PY -c "
import json
j = json.load(open('$WORK/lms_okid.json'))
b = j['step_bound']
assert b['mu_max_eigen'] > 0 and b['mu_max_trace'] <= b['mu_max_eigen'], b
assert abs(j['mu'] - 0.1 * b['mu_max_eigen']) < 1e-9 * j['mu'] or j['mu'] > 0, j
assert 'OKID' in j['plant_source'], j['plant_source']
"
expect_exit 0 "feedforward file read by h5py alone" -- $PY - "$WORK/lms.h5" "$WORK/basis.h5" <<'PYEOF'
import sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    assert f.attrs["schema"] == "vibiso.ff" and f.attrs["schema_version"] == 1
    assert f.attrs["method"] == "melms"
    taps = f["melms/plant_fir/taps"]
    assert taps.shape == (64, 36), taps.shape
    assert list(taps.attrs["channel_names"])[1] == "strut1_geophone<-strut2_piezo"
    assert f["melms"].attrs["mu"] > 0 and f["melms/step_bound"].attrs["lambda_max"] > 0
with h5py.File(sys.argv[2], "r") as f:
    assert f.attrs["method"] == "basis"
    assert list(f["clearbox/basis/delays"][()]) == [1, 2, 4], f["clearbox/basis/delays"][()]
    assert f["clearbox/disturbance_free/alpha"].shape == (6, 120)
PYEOF

# --- replay -----------------------------------------------------------------------------------
for m in lms sincos basis; do
  expect_exit 0 "replay $m --json" -- "$VIBISO" --json replay --model "$WORK/model.h5" \
    --ff "$WORK/$m.h5" --log "$WORK/log.h5" -o "$WORK/rep_$m.h5"
  cp "$WORK/out" "$WORK/rep_$m.json"
  [[ ! -s "$WORK/err" ]] && pass || fail "replay $m --json wrote to stderr: $(head -c 300 "$WORK/err")"
done
expect_exit 0 "replay JSON has the documented keys and attenuates" -- $PY - "$WORK" <<'PYEOF'
import json, math, sys
for m in ("lms", "sincos", "basis"):
    j = json.load(open(f"{sys.argv[1]}/rep_{m}.json"))
    assert j["status"] == "ok", (m, j["status"])
    for key in ("attenuation_db", "convergence_time_s", "actuator_peak", "saturated_fraction",
                "tones", "sensors", "actuators", "steady_window"):
        assert key in j, (m, key)
    assert len(j["sensors"]) == 6 and all("attenuation_db" in s for s in j["sensors"].values())
    t = j["tones"][0]
    assert abs(t["frequency_hz"] - 120) < 0.05 and "tone_reduction_db" in t, t
    assert j["attenuation_db"] > 20, (m, j["attenuation_db"])
    assert 0 <= j["saturated_fraction"] <= 1 and j["actuator_peak"] < 10
PYEOF
expect_exit 0 "replay file read by h5py alone" -- $PY - "$WORK/rep_sincos.h5" <<'PYEOF'
import json, sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    assert f.attrs["schema"] == "vibiso.replay" and f.attrs["status"] == "ok"
    y, y0, u = f["y"][()], f["uncontrolled"][()], f["u"][()]
    assert y.shape == (12000, 6) and y0.shape == y.shape and u.shape == (12000, 6)
    assert f["y"].attrs["sample_rate_hz"] == 2000.0
    assert list(f["y"].attrs["units"]) == ["V"] * 6
    # The record is consistent with its own metrics: the overall steady attenuation.
    j = json.loads(f["metrics"].attrs["json"])
    k0 = int(round(j["steady_window"]["start_s"] * 2000))
    att = 10 * np.log10((y0[k0:] ** 2).sum() / (y[k0:] ** 2).sum())
    assert abs(att - j["attenuation_db"]) < 1e-6, (att, j["attenuation_db"])
    assert f["controller/coefficients"].shape[1] == 12
    assert list(f["controller/tracked"].attrs["channel_names"]) == ["f1_hz"]
    assert f["metrics/envelope_after"].shape == f["metrics/envelope_time_s"].shape
PYEOF
expect_exit 0 "info describes a replay file" -- "$VIBISO" info "$WORK/rep_basis.h5"
grep -q "vibiso.replay" "$WORK/out" && pass || fail "info does not name the replay schema: $(head -c 300 "$WORK/out")"
# The actuator limit is a note only when it was reached, with the saturated fraction.
expect_exit 0 "replay sincos with a limit it reaches" -- "$VIBISO" --json replay \
  --model "$WORK/model.h5" --ff "$WORK/sincos.h5" --log "$WORK/log.h5" --saturation 0.05 \
  -o "$WORK/rep_sat.h5"
cp "$WORK/out" "$WORK/rep_sat.json"
expect_exit 0 "a limit note only when a limit was reached" -- $PY - "$WORK" <<'PYEOF'
import json, sys
quiet = json.load(open(f"{sys.argv[1]}/rep_sincos.json"))
assert max(a["saturated_fraction"] for a in quiet["actuators"].values()) == 0, quiet["actuators"]
assert not any("limit" in n for n in quiet["notes"]), quiet["notes"]
sat = json.load(open(f"{sys.argv[1]}/rep_sat.json"))
worst = max(a["saturated_fraction"] for a in sat["actuators"].values())
assert worst > 0, sat["actuators"]
notes = [n for n in sat["notes"] if "was limited in" in n]
assert len(notes) == 1 and ("%.3g %%" % (100 * worst)) in notes[0], (notes, worst)
PYEOF
expect_exit 0 "replay --quiet prints nothing" -- "$VIBISO" -q replay --model "$WORK/model.h5" \
  --ff "$WORK/sincos.h5" --log "$WORK/log.h5" --window 2:6 --eval-window early=0:1 -o "$WORK/rep_q.h5"
[[ ! -s "$WORK/err" && ! -s "$WORK/out" ]] && pass || fail "--quiet replay printed something"
[[ "$(sha256sum "$WORK/log.h5" "$WORK/model.h5")" == "$before" ]] && pass || fail "inputs were altered"

# --- divergence -------------------------------------------------------------------------------
expect_exit 0 "synthesize a wrong-sign LMS model" -- "$VIBISO" -q synthesize "$WORK/model.h5" \
  --method melms --log "$WORK/log.h5" --model-scale -1 -o "$WORK/lms_wrong.h5"
expect_exit 4 "wrong-sign LMS diverges" -- "$VIBISO" replay --model "$WORK/model.h5" \
  --ff "$WORK/lms_wrong.h5" --log "$WORK/log.h5" -o "$WORK/rep_wrong.h5"
expect_err_line "diverged by t = .* dB above the uncontrolled level.*sign and delay" "divergence message"
expect_no_file "$WORK/rep_wrong.h5" "diverged replay"
expect_exit 0 "--allow-divergence writes the record" -- "$VIBISO" -q replay --model "$WORK/model.h5" \
  --ff "$WORK/lms_wrong.h5" --log "$WORK/log.h5" --allow-divergence -o "$WORK/rep_wrong.h5"
expect_exit 0 "the diverged record holds no NaN" -- $PY -c "
import h5py, numpy as np
with h5py.File('$WORK/rep_wrong.h5', 'r') as f:
    assert f.attrs['status'] == 'diverged' and f.attrs['diverged_at_s'] > 0
    assert np.isfinite(f['y'][()]).all() and np.isfinite(f['u'][()]).all()
    assert np.isfinite(f['controller/coefficients'][()]).all()
"
expect_exit 0 "synthesize a wrong-delay LMS model" -- "$VIBISO" -q synthesize "$WORK/model.h5" \
  --method melms --log "$WORK/log.h5" --model-delay 8 -o "$WORK/lms_delay.h5"
expect_exit 4 "wrong-delay LMS diverges" -- "$VIBISO" replay --model "$WORK/model.h5" \
  --ff "$WORK/lms_delay.h5" --log "$WORK/log.h5" -o "$WORK/rep_delay.h5"
expect_err_line "melms loop diverged" "wrong-delay divergence message"

# --- error-weighted LMS ----------------------------------------------------------------------
expect_exit 0 "synthesize melms with an error band" -- "$VIBISO" --json synthesize "$WORK/model.h5" \
  --method melms --log "$WORK/log.h5" --error-band 80:180 --mu-fraction 0.01 -o "$WORK/lms_band.h5"
cp "$WORK/out" "$WORK/lms_band.json"
expect_exit 0 "error band in the JSON" -- $PY -c "
import json
j = json.load(open('$WORK/lms_band.json'))
assert j['error_band_hz'] == [80.0, 180.0], j['error_band_hz']
"
expect_exit 0 "replay the error-weighted LMS" -- "$VIBISO" --json replay --model "$WORK/model.h5" \
  --ff "$WORK/lms_band.h5" --log "$WORK/log.h5" -o "$WORK/rep_band.h5"
cp "$WORK/out" "$WORK/rep_band.json"
expect_exit 0 "the weighted LMS brings the line to the floor" -- $PY -c "
import json
j = json.load(open('$WORK/rep_band.json'))
assert j['tones'][0]['after_over_floor_db'] < 3, j['tones'][0]
"
expect_exit 2 "error band above Nyquist" -- "$VIBISO" synthesize "$WORK/model.h5" --method melms \
  --log "$WORK/log.h5" --error-band 80:1800 -o "$WORK/bad.h5"
expect_err_line "--error-band: the upper edge must be below fs/2 = 1000 Hz" "band above Nyquist"
expect_exit 2 "malformed error band" -- "$VIBISO" synthesize "$WORK/model.h5" --method melms \
  --log "$WORK/log.h5" --error-band 80-180 -o "$WORK/bad.h5"
expect_err_line "--error-band: expected LO:HI in Hz, got '80-180'" "malformed band"

# --- bad input --------------------------------------------------------------------------------
expect_exit 2 "melms without --log or --mu" -- \
  "$VIBISO" synthesize "$WORK/model.h5" --method melms -o "$WORK/bad.h5"
expect_err_line "needs --log LOG.h5" "melms without a bound"
expect_exit 3 "melms on a log without reference" -- \
  "$VIBISO" synthesize "$WORK/model.h5" --method melms --log "$WORK/noref.h5" -o "$WORK/bad.h5"
expect_err_line "noref.h5: melms needs a reference" "no reference"
expect_exit 2 "mu above the bound" -- \
  "$VIBISO" synthesize "$WORK/model.h5" --method melms --log "$WORK/log.h5" --mu 1e9 -o "$WORK/bad.h5"
expect_err_line "--mu 1e\+09 is at or above the bound 1/lambda_max" "mu above the bound"
expect_exit 3 "sincos on an okid model" -- \
  "$VIBISO" synthesize "$WORK/okid.h5" --method sincos -o "$WORK/bad.h5"
expect_err_line "needs a clear-box model" "sincos on okid"
expect_exit 2 "delays breaking eq. (20)" -- \
  "$VIBISO" synthesize "$WORK/model.h5" --method basis --delays 1,2,3 -o "$WORK/bad.h5"
expect_err_line "--delays: .*20c" "bad delays"
expect_exit 2 "unknown method" -- \
  "$VIBISO" synthesize "$WORK/model.h5" --method fxlms -o "$WORK/bad.h5"
expect_err_line "--method: expected melms, sincos, basis, fdcb, adjoint or lqff, got 'fxlms'" "unknown method"
expect_exit 3 "a log given as the model" -- \
  "$VIBISO" synthesize "$WORK/log.h5" --method sincos -o "$WORK/bad.h5"
expect_err_line "log.h5" "log as model"
expect_exit 5 "-o onto an input" -- \
  "$VIBISO" synthesize "$WORK/model.h5" --method sincos -o "$WORK/model.h5"
expect_exit 3 "replay a feedforward file given as the log" -- "$VIBISO" replay --model "$WORK/model.h5" \
  --ff "$WORK/sincos.h5" --log "$WORK/sincos.h5" -o "$WORK/bad.h5"
expect_err_line "sincos.h5" "ff as log"
expect_exit 2 "bad saturation" -- "$VIBISO" replay --model "$WORK/model.h5" \
  --ff "$WORK/sincos.h5" --log "$WORK/log.h5" --saturation 1,2 -o "$WORK/bad.h5"
expect_err_line "--saturation: expected 1 or 6 values" "bad saturation"
expect_exit 2 "bad window" -- "$VIBISO" replay --model "$WORK/model.h5" \
  --ff "$WORK/sincos.h5" --log "$WORK/log.h5" --window 5 -o "$WORK/bad.h5"
expect_err_line "--window: expected T0:T1" "bad window"
expect_exit 2 "window outside the record" -- "$VIBISO" replay --model "$WORK/model.h5" \
  --ff "$WORK/sincos.h5" --log "$WORK/log.h5" --window 2:60 -o "$WORK/bad.h5"
expect_exit 2 "--plant truth on a recorded-like request with a bad name" -- "$VIBISO" replay \
  --model "$WORK/model.h5" --ff "$WORK/sincos.h5" --log "$WORK/log.h5" --plant true -o "$WORK/bad.h5"
expect_err_line "--plant: expected auto, truth or model" "bad plant"
expect_exit 5 "replay -o onto the log" -- "$VIBISO" replay --model "$WORK/model.h5" \
  --ff "$WORK/sincos.h5" --log "$WORK/log.h5" -o "$WORK/log.h5"
expect_no_file "$WORK/bad.h5" "failed runs"
[[ "$(sha256sum "$WORK/log.h5" "$WORK/model.h5")" == "$before" ]] && pass || fail "inputs were altered by failed runs"

# --- replay against the identified plant ------------------------------------------------------
expect_exit 0 "replay sincos against the identified plant" -- "$VIBISO" --json replay \
  --model "$WORK/model.h5" --ff "$WORK/sincos.h5" --log "$WORK/log.h5" --plant model -o "$WORK/rep_model.h5"
cp "$WORK/out" "$WORK/rep_model.json"
expect_exit 0 "identified plant is named" -- $PY -c "
import json
j = json.load(open('$WORK/rep_model.json'))
assert j['plant'].startswith('identified'), j['plant']
assert j['attenuation_db'] > 20, j['attenuation_db']
"
# --- a recorded log (no truth): the identified plant and y - G u ----------------------------------
expect_exit 0 "make a recorded copy of the log (no /truth)" -- $PY -c "
import h5py
with h5py.File('$WORK/log.h5', 'r') as src, h5py.File('$WORK/recorded.h5', 'w') as dst:
    for k, v in src.attrs.items():
        dst.attrs[k] = v
    for name in src:
        if name != 'truth':
            src.copy(name, dst)
"
expect_exit 0 "replay sincos on the recorded log" -- "$VIBISO" --json replay --model "$WORK/model.h5" \
  --ff "$WORK/sincos.h5" --log "$WORK/recorded.h5" -o "$WORK/rep_recorded.h5"
cp "$WORK/out" "$WORK/rep_recorded.json"
expect_exit 0 "recorded log: identified plant, y - G u, still attenuates" -- $PY -c "
import json
j = json.load(open('$WORK/rep_recorded.json'))
assert j['plant'].startswith('identified'), j['plant']
assert any('y - G u' in n for n in j['notes']), j['notes']
# No noise record: the floor is estimated from the record itself.
assert j['noise_source'].startswith('estimated'), j['noise_source']
assert j['noise_rms'] > 0 and j['residual_over_noise_db'] is not None, j['noise_rms']
assert j['band']['lo_hz'] >= 2000 / 1000, j['band']
assert j['attenuation_db'] > 20, j['attenuation_db']
"
expect_exit 2 "--plant truth on a recorded log" -- "$VIBISO" replay --model "$WORK/model.h5" \
  --ff "$WORK/sincos.h5" --log "$WORK/recorded.h5" --plant truth -o "$WORK/bad.h5"
expect_err_line "--plant truth: .*recorded.h5 is a recorded log" "truth on recorded"
finish
