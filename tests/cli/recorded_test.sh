#!/usr/bin/env bash
# A recorded-style log end to end: a simulated uqp-fixed-tone run written out as a DAQ writes
# it (';', a time column, 'name [unit]' headers in mV and V, a comment preamble, 2-8 mV offsets,
# drift, clipping; truth stripped: tests/cli/make_daq_csv.py), then ingest -> identify ->
# synthesize -> replay with no hand-editing. Each controller's figures on the recorded path must
# come within 3 dB of the same pipeline on the simulated log with its truth, over the same band:
# the 120 Hz line reduction and the band attenuation; and the replay must say what it did
# (band, model error, clipped samples, floor). Then the cross-file checks: a design in V
# against a log in mV.
source "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3
STUDY="$SRC/pipelines/uqp-fixed-tone/study.toml"

expect_exit 0 "simulate the study" -- "$VIBISO" -q simulate --scenario "$STUDY" -o "$WORK/log.h5"
expect_exit 0 "identify on the simulated log" -- \
  "$VIBISO" -q identify "$WORK/log.h5" --config "$STUDY" -o "$WORK/model.h5"
expect_exit 0 "write it out as a DAQ would" -- $PY "$SRC/tests/cli/make_daq_csv.py" \
  "$WORK/log.h5" "$WORK/daq.csv"
csv_sum=$(sha256sum "$WORK/daq.csv")
expect_exit 0 "ingest the DAQ file with its time column and header units" -- \
  "$VIBISO" --json ingest "$WORK/daq.csv" -o "$WORK/rec.h5" --time-column time \
  --inputs piezo1,piezo2,piezo3,piezo4,piezo5,piezo6 --outputs geo1,geo2,geo3,geo4,geo5,geo6 \
  --reference shaker
cp "$WORK/out" "$WORK/ingest.json"
expect_exit 0 "ingest: fs from the time column, names and units from the header, notes" -- $PY -c "
import json
j = json.load(open('$WORK/ingest.json'))
assert abs(j['sample_rate_hz'] - 2000) < 1e-6, j['sample_rate_hz']
assert [c['unit'] for c in j['channels']['y']] == ['mV'] * 6, j['channels']['y']
assert j['channels']['y'][0]['name'] == 'geo1' and j['channels']['u'][0]['unit'] == 'V'
notes = ' '.join(j['notes'])
assert 'offset' in notes and 'clipped' in notes and 'drift' in notes, j['notes']
"
expect_exit 0 "identify on the recorded log" -- \
  "$VIBISO" -q identify "$WORK/rec.h5" --config "$STUDY" -o "$WORK/model-rec.h5"

for m in sincos basis melms fdcb; do
  sim=(); rec=()
  if [[ $m == melms ]]; then
    sim=(--log "$WORK/log.h5" --error-band 80:180 --mu-fraction 0.01)
    rec=(--log "$WORK/rec.h5" --error-band 80:180 --mu-fraction 0.01)
  fi
  expect_exit 0 "synthesize $m (simulated)" -- "$VIBISO" -q synthesize "$WORK/model.h5" \
    --method $m "${sim[@]}" -o "$WORK/ff-$m.h5"
  expect_exit 0 "synthesize $m (recorded)" -- "$VIBISO" -q synthesize "$WORK/model-rec.h5" \
    --method $m "${rec[@]}" -o "$WORK/ffr-$m.h5"
  expect_exit 0 "replay $m on the recorded log" -- "$VIBISO" --json replay \
    --model "$WORK/model-rec.h5" --ff "$WORK/ffr-$m.h5" --log "$WORK/rec.h5" -o "$WORK/rr-$m.h5"
  cp "$WORK/out" "$WORK/rr-$m.json"
  lo=$($PY -c "import json; print(json.load(open('$WORK/rr-$m.json'))['band']['lo_hz'])")
  expect_exit 0 "replay $m on the simulated log (truth), same band" -- "$VIBISO" --json replay \
    --model "$WORK/model.h5" --ff "$WORK/ff-$m.h5" --log "$WORK/log.h5" --band "$lo:" \
    -o "$WORK/rt-$m.h5"
  cp "$WORK/out" "$WORK/rt-$m.json"
  expect_exit 0 "$m: recorded path within 3 dB of the truth path" -- $PY - "$WORK" $m <<'PYEOF'
import json, sys
w, m = sys.argv[1], sys.argv[2]
rr = json.load(open(f"{w}/rr-{m}.json"))
rt = json.load(open(f"{w}/rt-{m}.json"))
# Within 3 dB (the issue's acceptance): the recorded path's model differs from the truth and its
# record was clipped, offset and drifting, so a few tenths of a dB apart is what to expect.
for key in ("attenuation_db",):
    assert abs(rr[key] - rt[key]) < 3.0, (key, rr[key], rt[key])
tr, tt = rr["tones"][0]["tone_reduction_db"], rt["tones"][0]["tone_reduction_db"]
assert abs(tr - tt) < 3.0, ("120 Hz line", tr, tt)
assert rt["attenuation_db"] > 40 and tt > 60, (rt["attenuation_db"], tt)  # it did cancel
assert rr["convergence_time_s"] is not None and rr["convergence_time_s"] < 5, rr["convergence"]
# What the replay did is said: the band raised above the model error, the error's size and
# share, the clipped samples filled, the floor estimated from the record.
assert rr["band"]["lo_hz"] > 20 and "model" in rr["band"]["source"], rr["band"]
me = rr["model_error"]
assert me is not None and me["total_rms"] > 10 * me["band_rms"], me
notes = " ".join(rr["notes"])
assert "clipped runs" in notes and "geo1" in notes, rr["notes"]
assert rr["noise_source"].startswith("estimated") and rr["noise_rms"] > 0, rr["noise_source"]
assert rr["actuator_rms"] <= rr["actuator_peak"], (rr["actuator_rms"], rr["actuator_peak"])
print(f"{m}: band {rr['band']['lo_hz']:.1f} Hz: attenuation {rr['attenuation_db']:.2f} / "
      f"{rt['attenuation_db']:.2f} dB, 120 Hz {tr:.2f} / {tt:.2f} dB", file=sys.stderr)
PYEOF
done
[[ "$(sha256sum "$WORK/daq.csv")" == "$csv_sum" ]] && pass || fail "the DAQ file was modified"
# The report's comparison table says over which band each run's broadband figures are.
expect_exit 0 "report the recorded and the truth replays side by side" -- "$VIBISO" -q report \
  --no-pdf "$WORK/rr-sincos.h5" "$WORK/rt-sincos.h5" -o "$WORK/report"
expect_exit 0 "the comparison table has the band column" -- $PY - "$WORK" <<'PYEOF'
import csv, json, sys
w = sys.argv[1]
rows = list(csv.DictReader(open(f"{w}/report/tables/attenuation.csv")))
lo = json.load(open(f"{w}/rr-sincos.json"))["band"]["lo_hz"]
assert [r["band [Hz]"].split("-")[0] for r in rows] == [f"{lo:.3g}"] * 2, rows
assert float(rows[0]["largest actuator RMS [V]"]) <= float(rows[0]["largest actuator peak [V]"])
PYEOF

# --- names and units across files ---------------------------------------------------------------
# The simulated design is in V (the log's sensors), the recorded log in mV.
expect_exit 3 "a design in V against a log in mV" -- "$VIBISO" replay --model "$WORK/model-rec.h5" \
  --ff "$WORK/ff-sincos.h5" --log "$WORK/rec.h5" -o "$WORK/bad.h5"
expect_err_line "ff-sincos.h5.*channel|rec.h5.*ff-sincos.h5" "unit or name mismatch names both files"
expect_no_file "$WORK/bad.h5" "mismatch leaves no output"
# Same channels, different units: a model and design from the recorded log against a log whose
# sensors were re-ingested in V.
expect_exit 0 "re-ingest the sensors in V" -- $PY - "$WORK" <<'PYEOF'
import sys
w = sys.argv[1]
with open(f"{w}/daq.csv") as f, open(f"{w}/daq_v.csv", "w") as g:
    for line in f:
        if line.startswith("time"):
            line = line.replace("[mV]", "[V]")
            g.write(line)
            continue
        if line.startswith("#"):
            g.write(line)
            continue
        v = line.rstrip("\n").split(";")
        v[7:13] = [repr(float(x) * 1e-3) for x in v[7:13]]
        g.write(";".join(v) + "\n")
PYEOF
expect_exit 0 "ingest the V file" -- "$VIBISO" -q ingest "$WORK/daq_v.csv" -o "$WORK/rec_v.h5" \
  --time-column time --inputs piezo1,piezo2,piezo3,piezo4,piezo5,piezo6 \
  --outputs geo1,geo2,geo3,geo4,geo5,geo6 --reference shaker
expect_exit 3 "units differ: a one-line error with the factor" -- "$VIBISO" replay \
  --model "$WORK/model-rec.h5" --ff "$WORK/ffr-sincos.h5" --log "$WORK/rec_v.h5" -o "$WORK/bad.h5"
expect_err_line "rec_v.h5 and .*: y \(sensors\) channel 'geo1' is in V in one and mV in the other.*--unit-scale y=1000" \
  "unit mismatch names files, channel, units and the factor"
expect_no_file "$WORK/bad.h5" "unit mismatch leaves no output"
expect_exit 0 "--allow-unit-mismatch --unit-scale y=1000 converts the log" -- "$VIBISO" --json \
  replay --model "$WORK/model-rec.h5" --ff "$WORK/ffr-sincos.h5" --log "$WORK/rec_v.h5" \
  --allow-unit-mismatch --unit-scale y=1000 -o "$WORK/rr-v.h5"
cp "$WORK/out" "$WORK/rr-v.json"
expect_exit 0 "the converted replay is the mV replay, and says what it did" -- $PY -c "
import json
a = json.load(open('$WORK/rr-v.json')); b = json.load(open('$WORK/rr-sincos.json'))
assert abs(a['attenuation_db'] - b['attenuation_db']) < 0.05, (a['attenuation_db'], b['attenuation_db'])
notes = ' '.join(a['notes'])
assert 'multiplied by 1000' in notes and 'accepted by --allow-unit-mismatch' in notes, a['notes']
"
expect_exit 2 "--unit-scale with a bad group" -- "$VIBISO" replay --model "$WORK/model-rec.h5" \
  --ff "$WORK/ffr-sincos.h5" --log "$WORK/rec_v.h5" --unit-scale z=2 -o "$WORK/bad.h5"
expect_err_line "--unit-scale: expected GROUP=FACTOR" "bad --unit-scale"
expect_exit 2 "--band outside the record's range" -- "$VIBISO" replay --model "$WORK/model-rec.h5" \
  --ff "$WORK/ffr-sincos.h5" --log "$WORK/rec.h5" --band 1500:1000 -o "$WORK/bad.h5"
expect_err_line "--band: expected 0 <= LO < HI" "bad --band"
# An output-only record and one too short for the model-error estimate still replay, and say so.
expect_exit 0 "ingest the sensors alone" -- "$VIBISO" -q ingest "$WORK/daq.csv" -o "$WORK/oo.h5" \
  --time-column time --inputs none --outputs geo1,geo2,geo3,geo4,geo5,geo6 --reference shaker
expect_exit 0 "replay on the output-only record" -- "$VIBISO" --json replay \
  --model "$WORK/model-rec.h5" --ff "$WORK/ffr-sincos.h5" --log "$WORK/oo.h5" -o "$WORK/oo-rep.h5"
grep -q "without actuator channels: the uncontrolled record is the recorded y itself" "$WORK/out" \
  && pass || fail "output-only replay: no note saying y0 = y"
head -n 203 "$WORK/daq.csv" > "$WORK/short.csv"
expect_exit 0 "ingest 200 rows" -- "$VIBISO" -q ingest "$WORK/short.csv" -o "$WORK/short.h5" \
  --time-column time --inputs piezo1,piezo2,piezo3,piezo4,piezo5,piezo6 \
  --outputs geo1,geo2,geo3,geo4,geo5,geo6 --reference shaker
expect_exit 0 "replay on 200 rows" -- "$VIBISO" --json replay --model "$WORK/model-rec.h5" \
  --ff "$WORK/ffr-sincos.h5" --log "$WORK/short.h5" -o "$WORK/short-rep.h5"
grep -q "too short for the model-error estimate" "$WORK/out" && pass \
  || fail "short replay: no note about the model-error estimate"
expect_exit 2 "an update interval too short for the tracker names the flag" -- "$VIBISO" synthesize \
  "$WORK/model-rec.h5" --method sincos --update-interval 0.001 -o "$WORK/bad.h5"
expect_err_line "^vibiso: usage error: --update-interval: expected at least 8 samples" \
  "update interval error names the flag"
expect_no_file "$WORK/bad.h5" "short update interval leaves no output"
finish
