#!/usr/bin/env bash
# End-to-end test of `vibiso identify`: the three methods on small simulated logs, the model
# file read by h5py alone (docs/hdf5-schema.md, "Model files"), `vibiso info` on it, the study
# [identify] table, --validate, and bad input (one-line errors, documented exit codes, no
# output left, inputs untouched).
#   identify_test.sh VIBISO SRC
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3

expect_exit 0 "simulate uqp-120hz" -- "$VIBISO" -q simulate --scenario uqp-120hz --duration 4 -o "$WORK/log.h5"
expect_exit 0 "simulate a second uqp-120hz log" -- \
  "$VIBISO" -q simulate --scenario uqp-120hz --duration 3 --seed 7 -o "$WORK/other.h5"
expect_exit 0 "simulate random-mimo-small" -- \
  "$VIBISO" -q simulate --scenario random-mimo-small -o "$WORK/small.h5"
before=$(sha256sum "$WORK/log.h5")

# --- clearbox ---------------------------------------------------------------------------------
expect_exit 0 "clearbox on uqp-120hz" -- \
  "$VIBISO" identify "$WORK/log.h5" --plant-order 38 --max-tones 1 -o "$WORK/model.h5"
grep -q "mode" "$WORK/err" && pass || fail "clearbox summary has no mode table: $(head -c 300 "$WORK/err")"
grep -Eq "one-step" "$WORK/err" && pass || fail "clearbox summary has no fit figures"
[[ ! -s "$WORK/out" ]] && pass || fail "clearbox wrote to stdout without --json"
[[ "$(sha256sum "$WORK/log.h5")" == "$before" ]] && pass || fail "identify altered its input log"

expect_exit 0 "clearbox --json" -- \
  "$VIBISO" --json identify "$WORK/log.h5" --plant-order 38 --max-tones 1 -o "$WORK/model2.h5"
cp "$WORK/out" "$WORK/clearbox.json"
expect_exit 0 "clearbox JSON has the documented keys" -- $PY - "$WORK/clearbox.json" <<'PYEOF'
import json, sys
j = json.load(open(sys.argv[1]))
modes = j["clearbox"]["modes"]
dist = [m for m in modes if m["disturbance"]]
assert len(dist) == 1, dist
assert abs(dist[0]["frequency_hz"] - 120.0) < 0.05, dist
for m in modes:
    assert {"frequency_hz", "damping_ratio", "disturbance", "magnitude"} <= set(m), m
outs = j["validation"]["outputs"]
assert len(outs) == 6 and all("one_step_fit_pct" in o and "free_run_fit_pct" in o for o in outs)
assert "first" in j["validation"]["free_run"], j["validation"]["free_run"]
t = j["clearbox"]["tones"]
assert len(t) == 1 and abs(t[0]["frequency_hz"] - 120.0) < 1e-3, t
PYEOF

expect_exit 0 "h5py reads the clearbox model as documented" -- $PY - "$WORK/model.h5" <<'PYEOF'
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
assert f.attrs["schema"] == "vibiso.model" and int(f.attrs["schema_version"]) == 1
assert f.attrs["method"] == "clearbox"
assert float(f.attrs["sample_rate_hz"]) == 2000.0
q = len(f.attrs["output_names"]); m = len(f.attrs["input_names"])
g = f["clearbox"]; p = int(g.attrs["order"])
assert g["corrupted/alpha"].shape == (q, p * q) and g["corrupted/beta"].shape == (q, p * m)
assert g["disturbance_free/alpha"].shape == (q, p * q)
fr = g["modes/frequency_hz"][:]; dist = g["modes/disturbance"][:]
assert fr.ndim == 1 and fr.shape == dist.shape == (p * q,)
assert np.all(np.abs(fr[dist == 1] - 120.0) < 0.05), fr[dist == 1]
eta = g["eta"]
assert eta.shape == (int(f.attrs["n_samples"]) - p, q)
assert list(eta.attrs["channel_names"]) == list(f.attrs["output_names"])
assert int(eta.attrs["first_sample"]) == p and float(eta.attrs["sample_rate_hz"]) == 2000.0
assert g["tones/sensor_amplitude"].shape == (1, q)
red = g["disturbance_free/reduced"]
n = red["A"].shape[0]; assert red["B"].shape == (n, m) and red["C"].shape == (q, n)
assert g["validation/one_step_fit_pct"].shape == (q,)
assert "[identify]" in f.attrs["options"]
PYEOF

expect_exit 0 "info describes a model file" -- "$VIBISO" info "$WORK/model.h5"
grep -q "vibiso.model version 1" "$WORK/out" && pass || fail "info: $(head -c 300 "$WORK/out")"
grep -q "/clearbox/eta" "$WORK/out" && pass || fail "info does not list /clearbox/eta"
grep -q "not fully known" "$WORK/out" && fail "info does not know vibiso.model" || pass

# --- okid and frf -------------------------------------------------------------------------------
expect_exit 0 "okid on random-mimo-small" -- \
  "$VIBISO" --json identify "$WORK/small.h5" --method okid --plant-order 4 -o "$WORK/okid.h5"
cp "$WORK/out" "$WORK/okid.json"
expect_exit 0 "okid JSON has singular values and the order" -- $PY - "$WORK/okid.json" <<'PYEOF'
import json, sys
j = json.load(open(sys.argv[1]))["okid"]
assert j["order"] >= 1 and len(j["singular_values"]) >= j["order"] and j["order_rule"], j
PYEOF
expect_exit 0 "h5py reads the okid model" -- $PY - "$WORK/okid.h5" <<'PYEOF'
import sys, h5py
f = h5py.File(sys.argv[1], "r"); g = f["okid"]; n = int(g.attrs["order"])
assert g["model/A"].shape == (n, n) and g["observer_gain"].shape == (n, 2)
PYEOF
expect_exit 0 "frf on random-mimo-small" -- \
  "$VIBISO" --json identify "$WORK/small.h5" --method frf --segment-length 256 --fir-taps 64 -o "$WORK/frf.h5"
expect_exit 0 "h5py reads the frf model" -- $PY - "$WORK/frf.h5" <<'PYEOF'
import sys, h5py
f = h5py.File(sys.argv[1], "r")
assert f["frf/frequency_hz"].shape == (129,)
assert f["frf/response_real"].shape == (129, 4) and f["frf/coherence"].shape == (129, 2)
assert f["fir/taps"].shape == (64, 4)
assert list(f["fir/taps"].attrs["channel_names"])[1].endswith("<-" + list(f.attrs["input_names"])[1])
PYEOF

# --- study file and --validate --------------------------------------------------------------------
cat >"$WORK/study.toml" <<'TOML'
name = "study"
[plant]
name = "uqp"
[identify]
order = 8
damping_threshold = "auto"
TOML
expect_exit 0 "options from a study [identify] table" -- \
  "$VIBISO" --json identify "$WORK/log.h5" --config "$WORK/study.toml" --validate "$WORK/other.h5" -o "$WORK/m3.h5"
cp "$WORK/out" "$WORK/study.json"
expect_exit 0 "study order and --validate are applied" -- $PY - "$WORK/study.json" <<'PYEOF'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["clearbox"]["order"] == 8, j["clearbox"]["order"]
assert len(j["cross_validation"]["outputs"]) == 6
PYEOF
expect_exit 0 "the study file is also a valid scenario" -- \
  "$VIBISO" -q simulate --scenario "$WORK/study.toml" --duration 0.1 -o "$WORK/s.h5"

# --- bad input ------------------------------------------------------------------------------------
expect_exit 2 "no order and no plant-order bound" -- "$VIBISO" identify "$WORK/log.h5" -o "$WORK/bad.h5"
expect_err_line "plant-order" "missing bound names the option"
expect_no_file "$WORK/bad.h5" "usage error leaves no file"
expect_exit 2 "bad method" -- "$VIBISO" identify "$WORK/log.h5" --method arma --order 4 -o "$WORK/bad.h5"
expect_err_line "unknown method 'arma'" "bad method named"
expect_exit 2 "bad damping threshold" -- \
  "$VIBISO" identify "$WORK/log.h5" --order 4 --damping-threshold 2 -o "$WORK/bad.h5"
expect_err_line "damping-threshold" "bad threshold named"
expect_exit 3 "order too large for the record" -- \
  "$VIBISO" identify "$WORK/s.h5" --order 40 -o "$WORK/bad.h5"
expect_err_line "too few samples" "too-short record explained"
expect_no_file "$WORK/bad.h5" "input error leaves no file"
expect_exit 3 "missing log" -- "$VIBISO" identify "$WORK/nope.h5" --order 4 -o "$WORK/bad.h5"
expect_err_line "nope.h5" "missing log named"
expect_exit 3 "a model is not a log" -- "$VIBISO" identify "$WORK/model.h5" --order 4 -o "$WORK/bad.h5"
expect_err_line "vibiso.model" "wrong schema named"
expect_exit 5 "output onto the input" -- "$VIBISO" identify "$WORK/log.h5" --order 4 -o "$WORK/log.h5"
expect_err_line "same file as input" "refuses to overwrite the input"
[[ "$(sha256sum "$WORK/log.h5")" == "$before" ]] && pass || fail "the refused run altered the log"
cat >"$WORK/badstudy.toml" <<'TOML'
name = "x"
[plant]
name = "uqp"
[identify]
oder = 3
TOML
expect_exit 3 "unknown study key" -- "$VIBISO" identify "$WORK/log.h5" --config "$WORK/badstudy.toml" -o "$WORK/bad.h5"
expect_err_line "badstudy.toml.*oder" "unknown key named with the file"

# Output-only log: clearbox runs (AR model), okid is refused.
expect_exit 0 "ingest an output-only log" -- $PY - "$WORK/log.h5" "$WORK/y.csv" <<'PYEOF'
import sys, h5py, numpy as np
y = h5py.File(sys.argv[1], "r")["y"][:]
np.savetxt(sys.argv[2], y, delimiter=",", header=",".join(f"y{i+1}" for i in range(y.shape[1])), comments="")
PYEOF
expect_exit 0 "ingest the csv" -- "$VIBISO" -q ingest "$WORK/y.csv" --fs 2000 --inputs none --outputs y1,y2,y3,y4,y5,y6 -o "$WORK/yonly.h5"
expect_exit 3 "okid on an output-only log" -- \
  "$VIBISO" identify "$WORK/yonly.h5" --method okid --plant-order 4 -o "$WORK/bad.h5"
expect_err_line "no input channels" "output-only refusal explained"
expect_exit 0 "clearbox on an output-only log" -- \
  "$VIBISO" identify "$WORK/yonly.h5" --order 20 -o "$WORK/ar.h5"

# --- measured data in data/: identification runs and says what it found -------------------------
expect_exit 0 "ingest the DaISy dryer excerpt" -- "$VIBISO" -q ingest "$SRC/data/daisy_dryer.dat" \
  --fs 12.5 --inputs 1 --outputs 2 -o "$WORK/dryer.h5"
expect_exit 0 "okid on the dryer" -- "$VIBISO" identify "$WORK/dryer.h5" --method okid --plant-order 4 -o "$WORK/dryer-okid.h5"
grep -q "ERA order" "$WORK/err" && pass || fail "okid summary on the dryer: $(head -c 300 "$WORK/err")"
expect_exit 0 "clearbox on the dryer" -- "$VIBISO" identify "$WORK/dryer.h5" --order 5 -o "$WORK/dryer-cb.h5"
grep -q "one-step" "$WORK/err" && pass || fail "clearbox summary on the dryer"
# A state-space method takes the 120 Hz tone as an undamped plant mode: written, with a note.
expect_exit 0 "n4sid on the tone-corrupted log" -- "$VIBISO" identify "$WORK/log.h5" --method n4sid --plant-order 38 -o "$WORK/n4.h5"
grep -q "note: the identified plant model has an undamped mode .* at 1[12][0-9]\.[0-9]* Hz" "$WORK/err" && pass || fail "undamped-mode note: $(grep note "$WORK/err" | head -c 300)"

# --- measured records as users have them: offsets, parts, order by validation, unstable models --
expect_exit 0 "dryer, raw, --order auto" -- "$VIBISO" --json identify "$WORK/dryer.h5" --order auto -o "$WORK/dryer-auto.h5"
cp "$WORK/out" "$WORK/dryer-auto.json"
expect_exit 0 "the dryer's order is chosen by validation, its offsets noted" -- $PY - "$WORK/dryer-auto.json" <<'PYEOF'
import json, sys
j = json.load(open(sys.argv[1]))
sel = j["order_selection"]
assert 3 <= sel["chosen"] <= 5, sel["chosen"]
assert [c["order"] for c in sel["candidates"]][:3] == [1, 2, 3], sel["candidates"]
assert sum(c["chosen"] for c in sel["candidates"]) == 1
assert j["clearbox"]["order"] == sel["chosen"]
assert j["preprocessing"]["detrend"] == "mean"
assert j["preprocessing"]["validate_first_sample"] == 2 * j["n_samples"] // 3
fit = j["validation"]["outputs"][0]["free_run_fit_pct"]
assert fit > 80, fit  # out of sample, the last third
assert any("offset" in n and "removed (--detrend mean)" in n for n in j["notes"]), j["notes"]
assert j["unstable"] is False and 0 < j["plant_spectral_radius"] < 1
PYEOF
expect_exit 0 "dryer --order auto with okid" -- "$VIBISO" -q identify "$WORK/dryer.h5" --method okid --order auto -o "$WORK/dryer-okid-auto.h5"
expect_exit 2 "unknown --detrend" -- "$VIBISO" identify "$WORK/dryer.h5" --order 4 --detrend cubic -o "$WORK/bad.h5"
expect_err_line "--detrend.*none, mean or linear" "bad detrend named"
expect_exit 2 "--estimate beyond the record" -- "$VIBISO" identify "$WORK/dryer.h5" --order 4 --estimate 0:5000 -o "$WORK/bad.h5"
expect_err_line "^vibiso: usage error: --estimate 0:5000: expected 0 <= T0 < T1 <= " "estimate range explained"
expect_exit 2 "--validate-on reversed" -- "$VIBISO" identify "$WORK/dryer.h5" --order 4 --validate-on 50:10 -o "$WORK/bad.h5"
expect_err_line "--validate-on 50:10" "validation range explained"
head -40 "$SRC/data/daisy_dryer.dat" > "$WORK/dryer40.dat"
expect_exit 0 "ingest 40 samples of the dryer" -- "$VIBISO" -q ingest "$WORK/dryer40.dat" --fs 12.5 --inputs 1 --outputs 2 -o "$WORK/dryer40.h5"
expect_exit 2 "--order auto on a too-short record" -- "$VIBISO" identify "$WORK/dryer40.h5" --order auto -o "$WORK/bad.h5"
expect_err_line "--order auto: .*too short" "too-short auto explained"
expect_exit 2 "--order neither a number nor auto" -- "$VIBISO" identify "$WORK/dryer.h5" --order five -o "$WORK/bad.h5"
expect_err_line "--order: expected a whole number >= 1 or 'auto'" "bad order named"
[[ ! -e "$WORK/bad.h5" ]] && pass || fail "a refused identify left bad.h5 behind"
expect_exit 0 "a constant output column" -- $PY - "$SRC/data/daisy_dryer.dat" "$WORK/const.csv" <<'PYEOF'
import sys, numpy as np
d = np.loadtxt(sys.argv[1])
np.savetxt(sys.argv[2], np.column_stack([d, np.full(len(d), 2.5)]), delimiter=",")
PYEOF
expect_exit 0 "ingest it" -- "$VIBISO" -q ingest "$WORK/const.csv" --fs 12.5 --inputs 1 --outputs 2,3 -o "$WORK/const.h5"
expect_exit 3 "identify through a constant output" -- "$VIBISO" identify "$WORK/const.h5" --order 4 -o "$WORK/bad.h5"
expect_err_line "channel y2 is constant" "constant channel named"
expect_exit 0 "info notes the constant channel" -- "$VIBISO" info "$WORK/const.h5"
grep -q "y2: constant at 2.5" "$WORK/out" && pass || fail "info: no constant note: $(tail -5 "$WORK/out")"
# An ARX order far above what the dryer supports: a growing mode, refused unless allowed.
expect_exit 0 "ingest the DaISy CD-player arm" -- "$VIBISO" -q ingest "$SRC/data/daisy_cd_player_arm.dat" \
  --fs 1 --inputs 1,2 --outputs 3,4 -o "$WORK/cd.h5"
expect_exit 4 "an unstable clear-box model is refused" -- "$VIBISO" identify "$WORK/cd.h5" --order 8 -o "$WORK/bad.h5"
expect_err_line "unstable \(spectral radius 1\.[0-9]+.*--allow-unstable" "unstable model explained"
[[ ! -e "$WORK/bad.h5" ]] && pass || fail "the refused unstable model was written"
expect_exit 0 "--allow-unstable writes it with a note" -- "$VIBISO" --json identify "$WORK/cd.h5" --order 8 --allow-unstable -o "$WORK/cd-unstable.h5"
cp "$WORK/out" "$WORK/cd-unstable.json"
expect_exit 0 "the unstable model's JSON says so" -- $PY - "$WORK/cd-unstable.json" <<'PYEOF'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["unstable"] is True and j["plant_spectral_radius"] > 1, j["plant_spectral_radius"]
assert not any(m["disturbance"] and (m["z_real"] ** 2 + m["z_imag"] ** 2) ** 0.5 > 1.001
               for m in j["clearbox"]["modes"]), "a mode outside the circle flagged as a tone"
v = j["validation"]
assert v["free_run_diverged_at_sample"] is not None, v
assert all(o["free_run_fit_pct"] is None for o in v["outputs"]), v["outputs"]
assert any("unstable" in n for n in j["notes"]), j["notes"]
PYEOF

# --- okid on a log with a periodic disturbance: --disturbance-frequencies ---------------------
# The naval mount's machinery (60, 120, 180 Hz) runs while the shakers' white noise excites the
# plant. OKID's observer regression predicts the harmonics from past outputs and takes them for
# plant (nearly cancelling pole-zero pairs on the unit circle), so its response at exactly those
# frequencies is far off (OKID 120-160 % on a 30 s log); with the tones fitted and removed from
# u and y first it is within 10 % of the true plant's (measured 3 % at 60 Hz, < 1 % at 120 and
# 180 Hz for 30 states on 30 s; 20 s here).
expect_exit 0 "simulate naval-mount-60hz" -- \
  "$VIBISO" -q simulate --scenario naval-mount-60hz -o "$WORK/naval.h5"
expect_exit 0 "okid on the naval log without the disturbance's frequencies" -- \
  "$VIBISO" --json identify "$WORK/naval.h5" --method okid --plant-order 24 --model-order 30 \
  --allow-unstable -o "$WORK/naval-okid.h5"
cp "$WORK/out" "$WORK/naval-okid.json"
grep -q "lightly damped modes.*--disturbance-frequencies" "$WORK/naval-okid.json" && pass ||
  fail "okid on the naval log does not say its undamped modes may be the disturbance: $(head -c 400 "$WORK/naval-okid.json")"
expect_exit 0 "okid --disturbance-frequencies 60,120,180 on the naval log" -- \
  "$VIBISO" --json identify "$WORK/naval.h5" --method okid --plant-order 24 --model-order 30 \
  --disturbance-frequencies 60,120,180 -o "$WORK/naval-okid-tones.h5"
cp "$WORK/out" "$WORK/naval-okid-tones.json"
grep -q "lightly damped" "$WORK/naval-okid-tones.json" &&
  fail "the lightly-damped note with the tones removed: $(cat "$WORK/naval-okid-tones.json")" || pass
expect_exit 0 "okid's response at the harmonics: off without, within 10 % with the tones removed" -- \
  $PY - "$WORK/naval.h5" "$WORK/naval-okid.h5" "$WORK/naval-okid-tones.h5" "$WORK/naval-okid-tones.json" <<'PYEOF'
import json, sys
import h5py, numpy as np
def response(g, f, fs):
    A, B, C, D = (g[x][...] for x in "ABCD")
    z = np.exp(2j * np.pi * f / fs)
    return C @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B) + D
log = h5py.File(sys.argv[1], "r")
fs = log["y"].attrs["sample_rate_hz"]
truth = log["truth/plant"]
def errors(path):
    m = h5py.File(path, "r")["okid/model"]
    return [np.linalg.norm(response(m, f, fs) - response(truth, f, fs)) /
            np.linalg.norm(response(truth, f, fs)) for f in (60.0, 120.0, 180.0)]
raw, removed = errors(sys.argv[2]), errors(sys.argv[3])
print("relative error of G at 60/120/180 Hz: raw", raw, "tones removed", removed)
assert min(raw) > 0.5, raw
assert max(removed) < 0.10, removed
j = json.load(open(sys.argv[4]))
tones = j["preprocessing"]["disturbance_tones_removed"]
# The frequencies as refined by the tone fit: the scenario's exact harmonics to its precision.
assert all(abs(t["frequency_hz"] - f) < 1e-3 for t, f in zip(tones, [60.0, 120.0, 180.0])), tones
# The 60 Hz tone is the largest at the sensors (about 1 V, the scenario's design).
assert max(tones[0]["y_amplitude"]) > max(tones[2]["y_amplitude"]) > 0, tones
m = h5py.File(sys.argv[3], "r")["preprocessing"]
assert np.allclose(m["removed_tone_frequency_hz"][...], [60.0, 120.0, 180.0], atol=1e-3)
assert m["y_removed_tone_amplitude"].shape == (3, 6) and m["u_removed_tone_phase_rad"].shape == (3, 6)
PYEOF
# The same log as a DAQ writes it (sensors in mV with offsets and drift, a 9-digit time column:
# the rate ingest derives is 8e-6 off, so 60 Hz "as given" is not the record's 60 Hz; truth
# stripped). The tone fit refines the frequencies before the removal: measured 0.2 % at 60 Hz
# here, 23 % with the frequencies as given.
expect_exit 0 "write the naval log out as a DAQ would" -- $PY "$SRC/tests/cli/make_daq_csv.py" \
  "$WORK/naval.h5" "$WORK/naval-daq.csv"
expect_exit 0 "ingest the naval DAQ file" -- "$VIBISO" -q ingest "$WORK/naval-daq.csv" \
  -o "$WORK/naval-rec.h5" --time-column time --reference shaker \
  --inputs piezo1,piezo2,piezo3,piezo4,piezo5,piezo6 --outputs geo1,geo2,geo3,geo4,geo5,geo6
expect_exit 0 "okid --disturbance-frequencies on the recorded-style naval log" -- \
  "$VIBISO" -q identify "$WORK/naval-rec.h5" --method okid --plant-order 24 --model-order 30 \
  --detrend linear --disturbance-frequencies 60,120,180 -o "$WORK/naval-rec-okid.h5"
expect_exit 0 "the recorded-style log's okid model within 10 % of the true plant at the harmonics" -- \
  $PY - "$WORK/naval.h5" "$WORK/naval-rec-okid.h5" <<'PYEOF'
import sys
import h5py, numpy as np
truth = h5py.File(sys.argv[1], "r")["truth/plant"]
model = h5py.File(sys.argv[2], "r")["okid/model"]
def response(g, f, fs, scale):
    A, B, C, D = (g[x][...] for x in "ABCD")
    z = np.exp(2j * np.pi * f / fs)
    return (C @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B) + D) / scale
rec = h5py.File(sys.argv[2].replace("-okid", ""), "r")
fs_rec = rec["y"].attrs["sample_rate_hz"]
# The sensors are in mV on the recording (V on the simulation); the record's own rate places
# the model's frequencies.
for f in (60.0, 120.0, 180.0):
    g_true = response(truth, f, 2400.0, 1.0)
    g_model = response(model, f * fs_rec / 2400.0, fs_rec, 1000.0)
    err = np.linalg.norm(g_model - g_true) / np.linalg.norm(g_true)
    print(f"{f:g} Hz: {100 * err:.2f} %")
    assert err < 0.10, (f, err)
PYEOF
expect_exit 2 "--disturbance-frequencies with the clear box" -- \
  "$VIBISO" identify "$WORK/naval.h5" --order 30 --disturbance-frequencies 60 -o "$WORK/bad.h5"
expect_err_line "disturbance-frequencies.*clear box" "clear box refuses the tones option"
expect_exit 2 "--disturbance-frequencies above fs/2" -- \
  "$VIBISO" identify "$WORK/naval.h5" --method okid --plant-order 24 --disturbance-frequencies 60,1300 -o "$WORK/bad.h5"
expect_err_line "disturbance-frequencies: expected each in \(0, fs / 2\)" "a tone above fs/2"
expect_no_file "$WORK/bad.h5" "a refused --disturbance-frequencies"

expect_exit 0 "ingest the CWRU bearing excerpt (output only)" -- "$VIBISO" -q ingest \
  "$SRC/data/cwru_130_de_fe_first2000.csv" --fs 12000 --inputs none --outputs de_accel,fe_accel -o "$WORK/cwru.h5"
expect_exit 0 "clearbox on the output-only bearing record" -- \
  "$VIBISO" --json identify "$WORK/cwru.h5" --order 30 --damping-threshold auto -o "$WORK/cwru-cb.h5"
cp "$WORK/out" "$WORK/cwru.json"
expect_exit 0 "the bearing record's mode table is reported" -- $PY - "$WORK/cwru.json" <<'PYEOF'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["inputs"] == [] and len(j["clearbox"]["modes"]) > 0, j["inputs"]
PYEOF

finish
