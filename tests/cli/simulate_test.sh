#!/usr/bin/env bash
# End-to-end tests of `vibiso simulate`: --list, every built-in scenario, determinism by seed,
# a study's own TOML file, --set, and bad inputs (one stderr line, the documented exit code, no
# output file).
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3  # Debian's python3 has numpy and h5py

# --- --list: one line per built-in scenario, with plant, fs and duration -----------------------
expect_exit 0 "--list" -- "$VIBISO" simulate --list
cp "$WORK/out" "$WORK/list"
names=$(awk '{print $1}' "$WORK/list")
[[ $(wc -l <"$WORK/list") -ge 6 ]] || fail "--list: fewer than 6 scenarios"
for n in uqp-120hz uqp-varying uqp-five-tones naval-mount-60hz sdof-microgravity random-mimo-small; do
  grep -Eq "^$n +[a-z-]+ +[0-9.]+ Hz +[0-9.]+ s +.+" "$WORK/list" && pass || fail "--list: no line for $n"
done
expect_exit 0 "--json --list" -- "$VIBISO" --json simulate --list
$PY -c "import json,sys; d=json.load(open('$WORK/out')); assert len(d) >= 6 and all('sample_rate_hz' in s for s in d)" \
  && pass || fail "--json --list is not a JSON array of scenarios"

# --- every built-in scenario simulates a short record ------------------------------------------
for n in $names; do
  expect_exit 0 "simulate $n" -- "$VIBISO" --quiet simulate --scenario "$n" --duration 0.5 -o "$WORK/$n.h5"
  [[ -s "$WORK/$n.h5" ]] && pass || fail "simulate $n: no log written"
  [[ ! -s "$WORK/err" ]] && pass || fail "simulate $n --quiet: wrote to stderr: $(head -c 200 "$WORK/err")"
done
$PY - "$WORK" $names <<'EOF' && pass || fail "built-in logs: wrong shapes, non-finite values or missing truth"
import sys, h5py, numpy as np
work, names = sys.argv[1], sys.argv[2:]
for n in names:
    with h5py.File(f"{work}/{n}.h5", "r") as f:
        y, u = f["y"][()], f["u"][()]
        fs = f["y"].attrs["sample_rate_hz"]
        assert y.shape[0] == round(0.5 * fs), (n, y.shape, fs)
        assert u.shape[0] == y.shape[0]
        for d in ("y", "u", "truth/disturbance", "truth/sensor_noise"):
            assert np.all(np.isfinite(f[d][()])), (n, d)
        assert "truth/plant/A" in f and "scenario" in f["truth"].attrs, n
        if n.startswith("uqp") or n.startswith("naval"):
            assert "x" in f, (n, "no reference")
EOF

# --- determinism: same seed -> identical datasets, another seed -> different noise -------------
run() { "$VIBISO" --quiet simulate --scenario random-mimo-small --duration 0.5 "$@"; }
run --seed 5 -o "$WORK/s5a.h5" && run --seed 5 -o "$WORK/s5b.h5" && run --seed 6 -o "$WORK/s6.h5" \
  && pass || fail "determinism runs failed"
$PY - "$WORK" <<'EOF' && pass || fail "same seed is not bit-identical, or another seed is"
import sys, h5py, numpy as np
w = sys.argv[1]
a, b, c = (h5py.File(f"{w}/{n}.h5", "r") for n in ("s5a", "s5b", "s6"))
for d in ("u", "y", "x", "truth/disturbance", "truth/sensor_noise", "truth/plant/A"):
    assert np.array_equal(a[d][()], b[d][()]), d
assert not np.array_equal(a["truth/sensor_noise"][()], c["truth/sensor_noise"][()])
assert not np.array_equal(a["y"][()], c["y"][()])
assert "seed = 6\n" in c["truth"].attrs["scenario"]
EOF

# --- a study's own scenario file, and --set / --json -------------------------------------------
study="$SRC/data/scenarios/uqp-multisine-id.toml"
expect_exit 0 "custom scenario file" -- "$VIBISO" --json simulate --scenario "$study" --duration 1 \
  --set disturbance.tones.0.frequency_hz=130 --set 'sensor_noise.rms=1e-6' -o "$WORK/study.h5"
$PY - "$WORK" <<'EOF' && pass || fail "custom scenario: summary or resolved scenario wrong"
import sys, json, h5py
w = sys.argv[1]
s = json.load(open(f"{w}/out"))
assert s["scenario"] == "uqp-multisine-id" and s["plant"] == "uqp" and s["n_samples"] == 2000, s
assert s["channels"] == {"u": 6, "y": 6, "x": 1}, s["channels"]
assert len(s["sensors"]) == 6 and s["sensors"][0]["y_rms"] > 0, s["sensors"]
with h5py.File(f"{w}/study.h5", "r") as f:
    sc = f["truth"].attrs["scenario"]
    assert "frequency_hz = 130.0" in sc and "rms = [1e-06, 1e-06" in sc, sc
    assert f["provenance/input_sha256"].shape == (1,)
EOF
expect_exit 0 "run-up scenario file" -- "$VIBISO" --quiet simulate \
  --scenario "$SRC/data/scenarios/naval-mount-runup.toml" --duration 1 -o "$WORK/runup.h5"

# The resolved scenario in a log is itself a scenario that reproduces the log.
$PY -c "import h5py; open('$WORK/resolved.toml','w').write(h5py.File('$WORK/s5a.h5','r')['truth'].attrs['scenario'])"
expect_exit 0 "resolved scenario" -- "$VIBISO" --quiet simulate --scenario "$WORK/resolved.toml" -o "$WORK/again.h5"
$PY -c "
import h5py, numpy as np
a, b = h5py.File('$WORK/s5a.h5', 'r'), h5py.File('$WORK/again.h5', 'r')
assert np.array_equal(a['y'][()], b['y'][()])" && pass || fail "resolved scenario does not reproduce the log"

# --- bad inputs: one line on stderr, documented exit code, no output file ----------------------
bad() {  # bad CODE PATTERN DESCRIPTION -- ARGS...
  local code="$1" pat="$2" what="$3"; shift 4
  rm -f "$WORK/bad.h5"*
  expect_exit "$code" "$what" -- "$VIBISO" simulate "$@"
  expect_err_line "$pat" "$what"
  expect_no_file "$WORK/bad.h5" "$what"
}
bad 2 "unknown scenario 'nope'.*uqp-120hz.*random-mimo-small" "unknown scenario" -- \
  --scenario nope -o "$WORK/bad.h5"
bad 2 "--set disturbance.tones.0.frequncy_hz=1: unknown key 'disturbance.tones.0.frequncy_hz'; valid keys in \[disturbance.tones.0\]: frequency_hz" \
  "unknown --set key" -- --scenario uqp-120hz --set disturbance.tones.0.frequncy_hz=1 -o "$WORK/bad.h5"
printf 'name = "broken"\n[plant]\nname = "uqp"\nfs_hz = = 2\n' >"$WORK/broken.toml"
bad 3 "broken.toml:4:[0-9]+: malformed TOML" "malformed TOML file" -- \
  --scenario "$WORK/broken.toml" -o "$WORK/bad.h5"
printf 'name = "typo"\n[plant]\nname = "uqp"\nfs = 2000.0\n' >"$WORK/typo.toml"
bad 3 "typo.toml:4: unknown key 'plant.fs'; valid keys in \[plant\]: name, parameters, fs_hz" \
  "unknown key in a file" -- --scenario "$WORK/typo.toml" -o "$WORK/bad.h5"
bad 2 "--duration -1: duration_s: value -1.0 is out of range" "negative duration" -- \
  --scenario uqp-120hz --duration -1 -o "$WORK/bad.h5"
bad 2 "--seed x: seed: expected an integer" "non-integer seed" -- \
  --scenario uqp-120hz --seed x -o "$WORK/bad.h5"
bad 2 "excitation.amplitude: peak 20.0 V exceeds the actuator limit 10.0 V" "excitation over the limit" -- \
  --scenario uqp-120hz --set excitation.amplitude=20 -o "$WORK/bad.h5"
bad 3 "missing.toml: cannot open" "missing scenario file" -- --scenario "$WORK/missing.toml" -o "$WORK/bad.h5"
bad 2 "--scenario is required" "no scenario" -- -o "$WORK/bad.h5"
bad 2 "-o/--output is required" "no output" -- --scenario uqp-120hz
rm -f "$WORK/nodir/bad.h5"*
expect_exit 5 "output directory missing" -- "$VIBISO" simulate --scenario uqp-120hz -o "$WORK/nodir/bad.h5"
expect_err_line "output directory .*nodir does not exist" "output directory missing"
expect_no_file "$WORK/nodir" "output directory missing"

# --compression: deflate-compressed datasets hold the same values; out-of-range level is usage.
expect_exit 0 "compressed simulate" -- run --seed 3 -o "$WORK/packed.h5" --compression 6
expect_exit 0 "uncompressed simulate" -- run --seed 3 -o "$WORK/plain.h5"
expect_exit 0 "compressed log has deflate and equal data" -- "$PY" -c '
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
assert a["y"].compression == "gzip", a["y"].compression
assert b["y"].compression is None
for d in ("u", "y", "truth/disturbance"):
    assert np.array_equal(a[d][...], b[d][...]), d
' "$WORK/packed.h5" "$WORK/plain.h5"
expect_exit 2 "compression level out of range" -- run -o "$WORK/bad-level.h5" --compression 10
expect_no_file "$WORK/bad-level.h5" "compression level out of range"

# An unknown command is named, with the commands there are.
expect_exit 2 "an unknown command" -- "$VIBISO" --json frobnicate -o "$WORK/x.h5"
expect_err_line "^vibiso: usage error: unknown command 'frobnicate' \(commands: simulate, ingest, .*export\)$" \
  "unknown command named"
finish
