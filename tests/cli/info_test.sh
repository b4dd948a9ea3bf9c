#!/usr/bin/env bash
# End-to-end test of `vibiso info`, plus the h5py contract check of the log format.
#   info_test.sh VIBISO SRC [SAMPLE_LOG_WRITER]
# The sample-log writer (tests/files/write_sample_log.cc, target files_write_sample_log) is the third
# argument, else $VIBISO_SAMPLE_LOG_WRITER, else found in the build tree beside the binary.
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3

WRITER="${3:-${VIBISO_SAMPLE_LOG_WRITER:-$(dirname "$VIBISO")/../../tests/files/files_write_sample_log}}"
if [[ ! -x "$WRITER" ]]; then
  fail "sample-log writer not found at $WRITER (build target files_write_sample_log)"
  finish
  exit 1
fi

# --- the writer's output, read with h5py alone (docs/hdf5-schema.md is the contract) ----------
expect_exit 0 "write sample log" -- "$WRITER" "$WORK/sample.h5"
expect_exit 0 "write output-only sample log" -- "$WRITER" "$WORK/outonly.h5" --output-only
expect_exit 0 "write compressed sample log" -- "$WRITER" "$WORK/packed.h5" --compression 6
expect_exit 0 "h5py reads the log as documented" -- $PY "$SRC/tests/files/read_log_h5py.py" "$WORK/sample.h5"
expect_exit 0 "h5py reads the output-only log (N x 0 /u)" -- \
  $PY "$SRC/tests/files/read_log_h5py.py" "$WORK/outonly.h5" --output-only
expect_exit 0 "h5py reads the compressed log" -- $PY "$SRC/tests/files/read_log_h5py.py" "$WORK/packed.h5"
expect_exit 1 "the h5py check can fail (wrong expectation)" -- \
  $PY "$SRC/tests/files/read_log_h5py.py" "$WORK/outonly.h5"

# --- text output -----------------------------------------------------------------------------
before=$(sha256sum "$WORK/sample.h5")
expect_exit 0 "info on a log" -- "$VIBISO" info "$WORK/sample.h5"
cp "$WORK/out" "$WORK/info.txt"
for want in "vibiso.log version 1" "1237 at 500 Hz = 2.474 s" "/u  1237 x 2  actuator commands" \
            "/y  1237 x 3  sensor outputs" "/x  1237 x 1" "acc_2" "m/s\^2" "drive_y" \
            "inputs/run1.csv  sha256 a{64}" "/truth/plant" "write_sample_log"; do
  if grep -Eq -- "$want" "$WORK/info.txt"; then pass; else fail "info text lacks /$want/"; fi
done
[[ -s "$WORK/err" ]] && fail "info wrote to stderr: $(cat "$WORK/err")" || pass
[[ "$(sha256sum "$WORK/sample.h5")" == "$before" ]] && pass || fail "info modified its input"

expect_exit 0 "info on an output-only log" -- "$VIBISO" info "$WORK/outonly.h5"
grep -q "/u  1237 x 0" "$WORK/out" && pass || fail "output-only /u not shown as 1237 x 0"

# --- JSON output: global flag, subcommand flag, with --quiet ----------------------------------
check_json() {  # check_json FILE DESCRIPTION: parses and checks facts against h5py's own numbers
  if $PY - "$1" "$WORK/sample.h5" <<'PYEOF'
import json, sys
import h5py, numpy as np
j = json.load(open(sys.argv[1]))
with h5py.File(sys.argv[2], "r") as f:
    y = f["y"][()]
assert j["schema"] == "vibiso.log" and j["schema_version"] == 1, j["schema"]
assert j["n_samples"] == 1237 and j["sample_rate_hz"] == 500.0
assert abs(j["duration_s"] - 1237 / 500.0) < 1e-12
series = {s["path"]: s for s in j["series"]}
assert set(series) >= {"/u", "/y", "/x", "/truth/disturbance"}, set(series)
ys = series["/y"]
assert [c["name"] for c in ys["channels"]] == ["acc_1", "acc_2", "acc_3"]
assert all(c["unit"] == "m/s^2" for c in ys["channels"])
rms = np.sqrt(np.mean(y ** 2, axis=0))  # independent of vibiso's streaming sum
for c, r in zip(ys["channels"], rms):
    assert abs(c["rms"] - r) <= 1e-12 * r, (c["rms"], r)
    assert c["non_finite"] == 0
assert j["provenance"]["inputs"] == [{"path": "inputs/run1.csv", "sha256": "a" * 64}]
assert j["provenance"]["command_line"].startswith("write_sample_log")
assert "/truth/plant" in [g["path"] for g in j["groups"]]
for c, col in zip(ys["channels"], y.T):  # the channel statistics against numpy's
    assert abs(c["mean"] - col.mean()) <= 1e-12 * max(1.0, abs(col.mean())), (c["mean"], col.mean())
    assert abs(c["std"] - col.std()) <= 1e-9 * col.std(), (c["std"], col.std())
    assert c["min"] == col.min() and c["max"] == col.max()
    assert c["clipped"] == 0
# The sample's accelerations ramp (a drift each) and one sits on an offset; the tacho too: the
# notes are those data-quality notes and nothing else.
assert all(("offset" in n) or ("drifts" in n) for n in j["notes"]), j["notes"]
assert any("/y acc_1: drifts" in n for n in j["notes"]), j["notes"]
PYEOF
  then pass; else fail "$2: JSON does not hold the expected facts"; fi
}
expect_exit 0 "global --json" -- "$VIBISO" --json info "$WORK/sample.h5"
check_json "$WORK/out" "global --json"
expect_exit 0 "subcommand --json" -- "$VIBISO" info "$WORK/sample.h5" --json
check_json "$WORK/out" "subcommand --json"
expect_exit 0 "--quiet --json" -- "$VIBISO" --quiet info --json "$WORK/sample.h5"
check_json "$WORK/out" "--quiet --json"

expect_exit 0 "subcommand --quiet" -- "$VIBISO" info "$WORK/sample.h5" --quiet
[[ -s "$WORK/err" ]] && fail "--quiet info wrote to stderr" || pass

# --- errors: exit code and one line on stderr --------------------------------------------------
expect_exit 3 "missing file" -- "$VIBISO" info "$WORK/nope.h5"
expect_err_line "^vibiso: input error: .*/nope\.h5: no such file$" "missing file message"

printf 'time,y1\n0,1\n' >"$WORK/table.csv"
expect_exit 3 "non-HDF5 file" -- "$VIBISO" info "$WORK/table.csv"
expect_err_line "table\.csv: not an HDF5 file" "non-HDF5 message"

expect_exit 3 "directory" -- "$VIBISO" info "$WORK"
expect_err_line "is a directory" "directory message"

$PY -c "
import h5py, sys
with h5py.File(sys.argv[1], 'w') as f:
    f['data'] = [[1.0, 2.0]]
with h5py.File(sys.argv[2], 'w') as f:
    f['data'] = [[1.0, 2.0]]
    f.attrs['schema'] = 'acme.daq'
" "$WORK/plain.h5" "$WORK/acme.h5" || fail "h5py could not write the foreign files"
expect_exit 3 "HDF5 without schema" -- "$VIBISO" info "$WORK/plain.h5"
expect_err_line "plain\.h5: HDF5 file but not a vibiso file: the root has no 'schema' attribute" \
  "HDF5-not-vibiso message"
expect_exit 3 "HDF5 with a foreign schema" -- "$VIBISO" --json info "$WORK/acme.h5"
expect_err_line "acme\.h5: HDF5 file but not a vibiso file: its schema attribute is 'acme\.daq'" \
  "foreign-schema message"
[[ -s "$WORK/out" ]] && fail "--json printed something on failure: $(head -c 200 "$WORK/out")" || pass

# A channel name that is not UTF-8 (a CSV header in another encoding) is kept as it is, and the
# JSON summaries print it with U+FFFD in its place instead of failing (found by fuzz/hdf5_fuzz.cc).
printf '\xff\xfey\n1\n2\n3\n' >"$WORK/latin.csv"
expect_exit 0 "--json ingest of a non-UTF-8 header" -- \
  "$VIBISO" --json ingest "$WORK/latin.csv" --inputs none --outputs 1 --fs 10 -o "$WORK/latin.h5"
expect_exit 0 "--json info of a non-UTF-8 channel name" -- "$VIBISO" --json info "$WORK/latin.h5"
if $PY -c "import json, sys; json.load(open(sys.argv[1], encoding='utf-8'))" "$WORK/out"; then
  pass
else
  fail "--json info printed no valid JSON for a non-UTF-8 channel name"
fi

expect_exit 2 "no file argument" -- "$VIBISO" info
expect_err_line "^vibiso: usage error:" "usage message"
expect_exit 2 "unknown option" -- "$VIBISO" info "$WORK/sample.h5" --frobnicate
finish
