#!/usr/bin/env bash
# End-to-end test of `vibiso export signals`: a short uqp-120hz study replayed with sincos (per
# sample) and fdcb (batch); the drive exported as CSV, WAV (float, pcm16) and .mat v7.3, each
# read back by Python alone (csv floats, a RIFF parser with numpy, h5py for v7.3) and compared
# with the replay file's /u; --period's last repetition and phase reference; a log; the
# documented --json keys; bad input (one-line errors, exit codes, no file left, inputs
# untouched).
#   export_test.sh VIBISO SRC
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3

expect_exit 0 "simulate uqp-120hz" -- "$VIBISO" -q simulate --scenario uqp-120hz --duration 4 -o "$WORK/log.h5"
expect_exit 0 "identify" -- "$VIBISO" -q identify "$WORK/log.h5" --order 20 -o "$WORK/model.h5"
expect_exit 0 "synthesize sincos" -- "$VIBISO" -q synthesize "$WORK/model.h5" --method sincos -o "$WORK/sincos.h5"
expect_exit 0 "replay sincos" -- "$VIBISO" -q replay --model "$WORK/model.h5" --ff "$WORK/sincos.h5" --log "$WORK/log.h5" -o "$WORK/rep.h5"
expect_exit 0 "synthesize fdcb" -- "$VIBISO" -q synthesize "$WORK/model.h5" --method fdcb -o "$WORK/fdcb.h5"
expect_exit 0 "replay fdcb" -- "$VIBISO" -q replay --model "$WORK/model.h5" --ff "$WORK/fdcb.h5" --log "$WORK/log.h5" -o "$WORK/fdcb_rep.h5"
before=$(sha256sum "$WORK/rep.h5" "$WORK/fdcb_rep.h5" "$WORK/log.h5")

# Reads a WAV file's fmt and data chunks: (fs, format tag, bits, frames x channels array).
cat >"$WORK/wav.py" <<'PYEOF'
import struct, numpy as np
def read_wav(path):
    b = open(path, "rb").read()
    assert b[:4] == b"RIFF" and b[8:12] == b"WAVE", b[:12]
    i, fmt, data = 12, None, None
    while i + 8 <= len(b):
        cid, size = b[i:i + 4], struct.unpack("<I", b[i + 4:i + 8])[0]
        body = b[i + 8:i + 8 + size]
        if cid == b"fmt ":
            tag, ch, fs, _, _, bits = struct.unpack("<HHIIHH", body[:16])
            if tag == 0xFFFE:  # WAVE_FORMAT_EXTENSIBLE: the real tag opens the subformat GUID
                tag = struct.unpack("<H", body[24:26])[0]
            fmt = (tag, ch, fs, bits)
        elif cid == b"data":
            data = body
        i += 8 + size + (size & 1)
    tag, ch, fs, bits = fmt
    if tag == 3:
        x = np.frombuffer(data, "<f4").astype(float)
    elif bits == 16:
        x = np.frombuffer(data, "<i2").astype(float) / 32768
    elif bits == 24:
        a = np.frombuffer(data, np.uint8).reshape(-1, 3).astype(np.int32)
        v = a[:, 0] | (a[:, 1] << 8) | (a[:, 2] << 16)
        x = np.where(v >= 1 << 23, v - (1 << 24), v).astype(float) / (1 << 23)
    return fs, tag, bits, x.reshape(-1, ch), b
PYEOF

# --- CSV ---------------------------------------------------------------------------------------
expect_exit 0 "export the drive as CSV --json" -- \
  "$VIBISO" --json export signals "$WORK/rep.h5" -o "$WORK/drive.csv"
cp "$WORK/out" "$WORK/csv.json"
expect_exit 0 "CSV: the header names channels and units, every value is /u's double" -- \
  $PY - "$WORK/drive.csv" "$WORK/rep.h5" "$WORK/csv.json" <<'PYEOF'
import sys, json, h5py, numpy as np
lines = open(sys.argv[1]).read().splitlines()
with h5py.File(sys.argv[2], "r") as f:
    u = f["u"][()]; fs = f.attrs["sample_rate_hz"]
    names = [str(n) for n in f["u"].attrs["channel_names"]]
    units = [str(n) for n in f["u"].attrs["units"]]
assert lines[0] == ",".join(["time [s]"] + [f"{n} [{u_}]" for n, u_ in zip(names, units)]), lines[0]
rows = np.array([[float(v) for v in l.split(",")] for l in lines[1:]])
assert rows.shape == (u.shape[0], u.shape[1] + 1), rows.shape
assert np.array_equal(rows[:, 1:], u), "CSV values differ from /u"
assert np.array_equal(rows[:, 0], np.arange(u.shape[0]) / fs)
j = json.load(open(sys.argv[3]))
for k in ["command", "input", "input_sha256", "schema", "method", "status", "format", "outputs",
          "sample_rate_hz", "n_samples", "first_sample", "rows", "start_s", "end_s", "signals", "wav",
          "mat_version", "period", "notes"]:
    assert k in j, k
assert j["format"] == "csv" and j["rows"] == u.shape[0] and j["period"] is None, j
assert [c["name"] for c in j["signals"][0]["channels"]] == names
PYEOF
fs=$($PY -c "import h5py; print(h5py.File('$WORK/rep.h5')['u'].attrs['sample_rate_hz'])")
m=$($PY -c "import h5py; print(h5py.File('$WORK/rep.h5')['u'].shape[1])")
expect_exit 0 "CSV read back by vibiso ingest" -- "$VIBISO" -q ingest "$WORK/drive.csv" --fs "$fs" \
  --inputs none --outputs "2-$((m + 1))" -o "$WORK/back.h5"
expect_exit 0 "ingested CSV equals /u" -- $PY -c "
import h5py, numpy as np
with h5py.File('$WORK/back.h5') as b, h5py.File('$WORK/rep.h5') as r:
    assert np.array_equal(b['y'][()], r['u'][()])
"
expect_exit 0 "export a range of two signals, one channel" -- "$VIBISO" -q export signals "$WORK/rep.h5" \
  --signals sensors,uncontrolled --channels 2 --range 1:2 -o "$WORK/two.csv"
expect_exit 0 "range and channel selection" -- $PY - "$WORK/two.csv" "$WORK/rep.h5" <<'PYEOF'
import sys, h5py, numpy as np
lines = open(sys.argv[1]).read().splitlines()
with h5py.File(sys.argv[2], "r") as f:
    fs = f.attrs["sample_rate_hz"]; k0, k1 = int(round(fs)), int(round(2 * fs))
    y = f["y"][k0:k1, 1]; y0 = f["uncontrolled"][k0:k1, 1]
    name = str(f["y"].attrs["channel_names"][1])
assert lines[0].split(",")[1].startswith("sensors:" + name), lines[0]
rows = np.array([[float(v) for v in l.split(",")] for l in lines[1:]])
assert rows.shape == (k1 - k0, 3) and rows[0, 0] == 1.0
assert np.array_equal(rows[:, 1], y) and np.array_equal(rows[:, 2], y0)
PYEOF

# --- WAV ---------------------------------------------------------------------------------------
expect_exit 0 "export the drive as float WAV --json" -- \
  "$VIBISO" --json export signals "$WORK/rep.h5" -o "$WORK/drive.wav"
cp "$WORK/out" "$WORK/wav.json"
expect_exit 0 "float WAV: u / full scale within float rounding; metadata and sidecar" -- \
  $PY - "$WORK/drive.wav" "$WORK/rep.h5" "$WORK/wav.json" "$WORK/wav.py" <<'PYEOF'
import sys, json, h5py, numpy as np
exec(open(sys.argv[4]).read())
fs, tag, bits, x, raw = read_wav(sys.argv[1])
with h5py.File(sys.argv[2], "r") as f:
    u = f["u"][()]; names = [str(n) for n in f["u"].attrs["channel_names"]]
    rate = f.attrs["sample_rate_hz"]
side = json.load(open(sys.argv[1] + ".json"))
j = json.load(open(sys.argv[3]))
assert j["outputs"] == [sys.argv[1], sys.argv[1] + ".json"], j["outputs"]
assert tag == 3 and bits == 32 and fs == rate and x.shape == u.shape, (tag, bits, fs, x.shape)
full = np.array([c["full_scale"] for c in side["channels"]])
peak = np.abs(u).max(axis=0)
assert np.all(full >= peak) and np.all(full <= 2.5 * peak), (full, peak)
# float32 rounding of value / full scale (< 1): 2^-24 of full scale
assert np.all(np.abs(x * full - u) <= 2.0 ** -24 * full), np.abs(x * full - u).max(axis=0)
for k in ["format", "version", "wav", "sample_rate_hz", "subtype", "sample_meaning", "signal", "dataset",
          "channels", "source", "range", "phase_reference", "command_line", "vibiso_version"]:
    assert k in side, k
assert side["subtype"] == "float" and side["dataset"] == "/u" and side["phase_reference"] is None
assert [c["name"] for c in side["channels"]] == names
assert side["source"]["sha256"] == j["input_sha256"] and len(j["input_sha256"]) == 64
# The scale is in the WAV's own INFO comment too.
assert b"sample value 1.0 = full scale" in raw and names[0].encode() in raw
PYEOF
expect_exit 0 "export pcm16 with a given full scale" -- "$VIBISO" -q export signals "$WORK/rep.h5" \
  --wav-subtype pcm16 --full-scale 2 -o "$WORK/d16.wav"
expect_exit 0 "pcm16: within one code of full scale" -- \
  $PY - "$WORK/d16.wav" "$WORK/rep.h5" "$WORK/wav.py" <<'PYEOF'
import sys, json, h5py, numpy as np
exec(open(sys.argv[3]).read())
fs, tag, bits, x, raw = read_wav(sys.argv[1])
with h5py.File(sys.argv[2], "r") as f:
    u = f["u"][()]
assert tag == 1 and bits == 16, (tag, bits)
# round(u / 2 * 32768) / 32768: half a code, one at +full scale
assert np.abs(x * 2 - u).max() <= 2 / 32768, np.abs(x * 2 - u).max()
assert json.load(open(sys.argv[1] + ".json"))["channels"][0]["full_scale"] == 2
PYEOF
expect_exit 2 "pcm16 beyond full scale is refused" -- "$VIBISO" export signals "$WORK/rep.h5" \
  --wav-subtype pcm16 --full-scale 1e-6 -o "$WORK/clip.wav"
expect_err_line "usage error: .*rep.h5: channel .* beyond --full-scale .*clip" "clip error names the channel"
expect_no_file "$WORK/clip.wav" "refused pcm16"

# --- .mat --------------------------------------------------------------------------------------
expect_exit 0 "export drive and sensors as .mat --json" -- \
  "$VIBISO" --json export signals "$WORK/rep.h5" --signals drive,sensors -o "$WORK/d.mat"
cp "$WORK/out" "$WORK/mat.json"
expect_exit 0 ".mat v7.3 read by h5py: drive, sensors, fs, t0, channel_names, units" -- \
  $PY - "$WORK/d.mat" "$WORK/rep.h5" "$WORK/mat.json" <<'PYEOF'
import sys, json, h5py, numpy as np
assert json.load(open(sys.argv[3]))["mat_version"] == "7.3"
assert open(sys.argv[1], "rb").read(19) == b"MATLAB 7.3 MAT-file"
with h5py.File(sys.argv[2], "r") as r, h5py.File(sys.argv[1], "r") as m:
    # MATLAB is column-major: h5py sees the transpose.
    assert np.array_equal(m["drive"][()].T, r["u"][()])
    assert np.array_equal(m["sensors"][()].T, r["y"][()])
    assert m["fs"][()].item() == r.attrs["sample_rate_hz"] and m["t0"][()].item() == 0
    def cell(name):
        return ["".join(map(chr, m[ref][()].ravel())) for ref in m[name][()].ravel()]
    names = [str(n) for n in r["u"].attrs["channel_names"]] + [str(n) for n in r["y"].attrs["channel_names"]]
    units = [str(n) for n in r["u"].attrs["units"]] + [str(n) for n in r["y"].attrs["units"]]
    assert cell("channel_names") == names, cell("channel_names")
    assert cell("units") == units, cell("units")
    assert cell("signals") == ["drive", "sensors"]
PYEOF

expect_exit 0 ".mat read back by vibiso ingest" -- "$VIBISO" -q ingest "$WORK/d.mat" --fs fs \
  --inputs none --outputs drive -o "$WORK/back_mat.h5"
expect_exit 0 "ingested .mat equals /u" -- $PY -c "
import h5py, numpy as np
with h5py.File('$WORK/back_mat.h5') as b, h5py.File('$WORK/rep.h5') as r:
    assert np.array_equal(b['y'][()], r['u'][()])
    assert b.attrs['sample_rate_hz'] == r.attrs['sample_rate_hz']
"

# --- --period (fdcb) ---------------------------------------------------------------------------
expect_exit 0 "export one period of the fdcb drive --json" -- \
  "$VIBISO" --json export signals "$WORK/fdcb_rep.h5" --period -o "$WORK/period.csv"
cp "$WORK/out" "$WORK/period.json"
expect_exit 0 "--mat period" -- "$VIBISO" -q export signals "$WORK/fdcb_rep.h5" --period -o "$WORK/period.mat"
expect_exit 0 "--wav period" -- "$VIBISO" -q export signals "$WORK/fdcb_rep.h5" --period -o "$WORK/period.wav"
expect_exit 0 "the period is the last complete repetition of /u, its start stated everywhere" -- \
  $PY - "$WORK/period.csv" "$WORK/fdcb_rep.h5" "$WORK/period.json" "$WORK/period.mat" "$WORK/period.wav.json" <<'PYEOF'
import sys, json, h5py, numpy as np
with h5py.File(sys.argv[2], "r") as f:
    u = f["u"][()]; fs = f.attrs["sample_rate_hz"]
    R = int(f["repetitions"].attrs["repetition_samples"])
n = u.shape[0]; start = (n // R - 1) * R
text = open(sys.argv[1]).read().splitlines()
pre = [l for l in text if l.startswith("#")]
assert f"# period_samples = {R}" in pre and f"# period_start_sample = {start}" in pre, pre
assert any("congruent to" in l and "phase_reference" in l for l in pre), pre
body = [l for l in text if not l.startswith("#")]
assert body[0].startswith("time [s],"), body[0]
rows = np.array([[float(v) for v in l.split(",")] for l in body[1:]])
assert rows.shape[0] == R and np.array_equal(rows[:, 1:], u[start:start + R])
assert rows[0, 0] == start / fs
j = json.load(open(sys.argv[3]))["period"]
assert j["start_sample"] == start and j["period_samples"] == R and j["start_s"] == start / fs, j
# fdcb on the 120 Hz tone has converged by the end of 4 s: the drive repeats.
assert j["change_from_previous"] < 0.05, j["change_from_previous"]
with h5py.File(sys.argv[4], "r") as m:
    assert m["period_start_s"][()].item() == start / fs
    assert m["period_start_sample"][()].item() == start and m["period_samples"][()].item() == R
    assert np.array_equal(m["drive"][()].T, u[start:start + R])
    assert "congruent to" in "".join(map(chr, m["phase_reference"][()].ravel()))
side = json.load(open(sys.argv[5]))
assert side["phase_reference"]["start_sample"] == start and side["range"]["samples"] == R
PYEOF
expect_exit 2 "--period on a per-sample method" -- "$VIBISO" export signals "$WORK/rep.h5" --period -o "$WORK/p.csv"
expect_err_line "usage error: .*rep.h5: --period: method 'sincos'" "--period names the method"
expect_no_file "$WORK/p.csv" "--period refused"

# --- a log -------------------------------------------------------------------------------------
expect_exit 0 "export a log's sensors" -- "$VIBISO" -q export signals "$WORK/log.h5" --signals sensors -o "$WORK/logy.csv"
expect_exit 0 "log sensors equal /y" -- $PY -c "
import h5py, numpy as np
rows = np.loadtxt('$WORK/logy.csv', delimiter=',', skiprows=1)
with h5py.File('$WORK/log.h5') as f:
    assert np.array_equal(rows[:, 1:], f['y'][()])
"
expect_exit 2 "a log has no uncontrolled" -- "$VIBISO" export signals "$WORK/log.h5" --signals uncontrolled -o "$WORK/x.csv"
expect_err_line "usage error: .*log.h5: --signals uncontrolled: .*replay files only" "log signals"

# --- divergence --------------------------------------------------------------------------------
expect_exit 0 "synthesize a wrong-sign LMS" -- "$VIBISO" -q synthesize "$WORK/model.h5" \
  --method melms --log "$WORK/log.h5" --model-scale -1 -o "$WORK/lms_wrong.h5"
expect_exit 0 "keep the diverged record" -- "$VIBISO" -q replay --model "$WORK/model.h5" \
  --ff "$WORK/lms_wrong.h5" --log "$WORK/log.h5" --allow-divergence -o "$WORK/div.h5"
expect_exit 3 "a diverged replay is refused" -- "$VIBISO" export signals "$WORK/div.h5" -o "$WORK/div.csv"
expect_err_line "input error: .*div.h5: the replay diverged at t = [0-9.]+ s.*--allow-diverged" "divergence named"
expect_no_file "$WORK/div.csv" "diverged refused"
expect_exit 0 "--allow-diverged exports it" -- "$VIBISO" -q export signals "$WORK/div.h5" --allow-diverged -o "$WORK/div.csv"

# --- bad input ---------------------------------------------------------------------------------
expect_exit 2 "unknown extension" -- "$VIBISO" export signals "$WORK/rep.h5" -o "$WORK/d.flac"
expect_err_line "usage error: .*d.flac: unknown extension '.flac'.*--format" "extension named"
expect_no_file "$WORK/d.flac" "unknown extension"
expect_exit 2 "unknown --format" -- "$VIBISO" export signals "$WORK/rep.h5" --format ogg -o "$WORK/d.csv2"
expect_err_line "usage error: --format 'ogg'" "format named"
expect_exit 2 "unknown channel" -- "$VIBISO" export signals "$WORK/rep.h5" --channels nosuch -o "$WORK/e.csv"
expect_err_line "usage error: .*rep.h5 \(drive /u\): --channels: no column 'nosuch'" "channel named"
expect_exit 2 "empty selection" -- "$VIBISO" export signals "$WORK/rep.h5" --channels none -o "$WORK/e.csv"
expect_err_line "usage error: .*--channels 'none' selects no channel" "empty selection"
expect_exit 2 "range outside the record" -- "$VIBISO" export signals "$WORK/rep.h5" --range 3:9 -o "$WORK/e.csv"
expect_err_line "usage error: .*rep.h5: --range 3:9 is outside the record" "range named"
expect_exit 2 "unknown signal" -- "$VIBISO" export signals "$WORK/rep.h5" --signals torque -o "$WORK/e.csv"
expect_err_line "usage error: --signals: unknown signal 'torque'" "signal named"
expect_exit 2 "two signals into one WAV" -- "$VIBISO" export signals "$WORK/rep.h5" --signals drive,sensors -o "$WORK/e.wav"
expect_err_line "usage error: --signals drive,sensors: a WAV file holds one signal" "wav signals"
expect_exit 3 "missing input" -- "$VIBISO" export signals "$WORK/nosuch.h5" -o "$WORK/e.csv"
expect_err_line "nosuch.h5" "missing input named"
expect_exit 3 "a model file is not exportable" -- "$VIBISO" export signals "$WORK/model.h5" -o "$WORK/e.csv"
expect_err_line "model.h5: schema is 'vibiso.model'" "schema named"
expect_exit 5 "the input as output" -- "$VIBISO" export signals "$WORK/rep.h5" --format csv -o "$WORK/rep.h5"
expect_no_file "$WORK/e." "bad input"
expect_exit 2 "export needs a subcommand" -- "$VIBISO" export
expect_exit 0 "--quiet prints nothing" -- "$VIBISO" -q export signals "$WORK/rep.h5" -o "$WORK/q.csv"
[[ ! -s "$WORK/err" && ! -s "$WORK/out" ]] && pass || fail "--quiet export printed something"
[[ "$(sha256sum "$WORK/rep.h5" "$WORK/fdcb_rep.h5" "$WORK/log.h5")" == "$before" ]] && pass || fail "inputs were altered"

finish
