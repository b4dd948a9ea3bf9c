#!/usr/bin/env bash
# End-to-end tests of `vibiso lines`: a harmonic family and an amplitude-modulated carrier in an
# output-only log, the JSON keys of docs/cli.md, the envelope, and every bad option: one stderr
# line naming it, the documented exit code (2 usage, 3 bad input).
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3

json_get() { "$PY" -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"; }
check_eq() { if [[ "$1" == "$2" ]]; then pass; else fail "$3: got '$1', expected '$2'"; fi; }

# Sensor 1: 50 Hz with harmonics 2 and 3 in white noise; sensor 2: a 600 Hz carrier modulated at
# 13 Hz (its spectrum: 587, 600, 613 Hz; no line at 13 Hz until the envelope is taken).
"$PY" - "$WORK/rec.csv" <<'PYEOF'
import sys, numpy as np
fs, n = 2000.0, 16000
t = np.arange(n) / fs
rng = np.random.default_rng(7)
y1 = (1.0 * np.cos(2 * np.pi * 50 * t + 0.3) + 0.5 * np.cos(2 * np.pi * 100 * t - 1.0)
      + 0.25 * np.cos(2 * np.pi * 150 * t + 2.0) + 0.2 * rng.standard_normal(n))
y2 = (1 + 0.5 * np.cos(2 * np.pi * 13 * t)) * np.cos(2 * np.pi * 600 * t) + 0.05 * rng.standard_normal(n)
np.savetxt(sys.argv[1], np.c_[y1, y2], delimiter=",", header="acc1,acc2", comments="", fmt="%.12g")
PYEOF
expect_exit 0 "ingest" -- "$VIBISO" -q ingest "$WORK/rec.csv" --fs 2000 --inputs none --outputs acc1,acc2 -o "$WORK/rec.h5"

# ---- JSON: keys and the family of sensor 1 ----------------------------------------------------
expect_exit 0 "lines --json" -- "$VIBISO" lines "$WORK/rec.h5" --json
cp "$WORK/out" "$WORK/lines.json"
[[ -s "$WORK/err" ]] && fail "lines --json wrote to stderr: $(cat "$WORK/err")" || pass
check_eq "$(json_get "$WORK/lines.json" "sorted(j.keys())")" \
  "['channels', 'envelope', 'families', 'line_width_ratio', 'lines', 'log', 'n_samples', 'sample_rate_hz', 'threshold_db', 'vibiso_version', 'window']" \
  "top-level keys"
check_eq "$(json_get "$WORK/lines.json" "sorted(j['lines'][0].keys())")" \
  "['amplitude', 'amplitude_se', 'band_rms', 'channel', 'damping', 'family', 'frequency_hz', 'frequency_se_hz', 'harmonic', 'kind', 'phase_rad', 'phase_se_rad', 'refined', 'snr_db', 'width_hz', 'width_ratio']" \
  "line keys"
check_eq "$(json_get "$WORK/lines.json" "sorted(j['families'][0].keys())")" \
  "['channel', 'fundamental_hz', 'fundamental_se_hz', 'harmonics', 'members']" "family keys"
check_eq "$(json_get "$WORK/lines.json" "[ (f['channel'], f['harmonics'], abs(f['fundamental_hz'] - 50) < 4 * f['fundamental_se_hz']) for f in j['families']]")" \
  "[('acc1', [1, 2, 3], True)]" "the 50 Hz family of acc1"
check_eq "$(json_get "$WORK/lines.json" "[round(l['frequency_hz']) for l in j['lines'] if l['channel'] == 'acc2']")" \
  "[587, 600, 613]" "acc2 without the envelope: carrier and sidebands"
check_eq "$(json_get "$WORK/lines.json" "all(j['lines'][m]['family'] == 0 for m in j['families'][0]['members']) and j['envelope'] is None")" \
  "True" "members point back to their family"

# ---- the envelope and --channels --------------------------------------------------------------
expect_exit 0 "lines --envelope" -- "$VIBISO" --json lines "$WORK/rec.h5" --channels acc2 --envelope 500:700
cp "$WORK/out" "$WORK/env.json"
check_eq "$(json_get "$WORK/env.json" "[c['name'] for c in j['channels']], j['envelope'] == {'lo_hz': 500.0, 'hi_hz': 700.0}")" \
  "['acc2'] True" "envelope of acc2 only"
check_eq "$(json_get "$WORK/env.json" "[(l['kind'], round(l['frequency_hz'], 2)) for l in j['lines']]")" \
  "[('line', 13.0)]" "the modulation frequency"
expect_exit 0 "--channels by number" -- "$VIBISO" --json lines "$WORK/rec.h5" --channels 1 --max-lines 2
check_eq "$(json_get "$WORK/out" "[c['name'] for c in j['channels']], len(j['lines'])")" "['acc1'] 2" "--channels 1 --max-lines 2"

# ---- text and --quiet -------------------------------------------------------------------------
expect_exit 0 "text" -- "$VIBISO" lines "$WORK/rec.h5"
grep -Eq "family 1: f0 = (49\.99|50\.00)[0-9]* \+- .* Hz, harmonics 1,2,3" "$WORK/err" && pass || fail "text lacks the family: $(cat "$WORK/err")"
[[ -s "$WORK/out" ]] && fail "text mode wrote to stdout" || pass
expect_exit 0 "quiet" -- "$VIBISO" lines "$WORK/rec.h5" --quiet
[[ -s "$WORK/err" || -s "$WORK/out" ]] && fail "--quiet printed something" || pass

# ---- errors -----------------------------------------------------------------------------------
expect_exit 2 "envelope LO > HI" -- "$VIBISO" lines "$WORK/rec.h5" --envelope 700:500
expect_err_line "^vibiso: usage error: --envelope: .*0 < LO < HI" "envelope LO > HI message"
expect_exit 2 "envelope above fs/2" -- "$VIBISO" lines "$WORK/rec.h5" --envelope 500:1500
expect_err_line "^vibiso: usage error: --envelope: HI = 1500 Hz must be below fs/2 = 1000" "envelope above fs/2 message"
expect_exit 2 "envelope not a range" -- "$VIBISO" lines "$WORK/rec.h5" --envelope 500
expect_err_line "--envelope" "envelope not a range message"
expect_exit 2 "unknown channel" -- "$VIBISO" lines "$WORK/rec.h5" --channels acc9
expect_err_line "^vibiso: usage error: --channels: 'acc9' is neither a sensor name \(acc1, acc2\)" "unknown channel message"
expect_exit 2 "channel number out of range" -- "$VIBISO" lines "$WORK/rec.h5" --channels 99999999999999999999
expect_err_line "^vibiso: usage error: --channels: '99999999999999999999' is neither" "channel number message"
expect_exit 2 "max-lines 0" -- "$VIBISO" lines "$WORK/rec.h5" --max-lines 0
expect_err_line "--max-lines must be >= 1" "max-lines message"
expect_exit 2 "threshold-db 0" -- "$VIBISO" lines "$WORK/rec.h5" --threshold-db 0
expect_err_line "--threshold-db must be > 0" "threshold message"
expect_exit 2 "segment-length too long" -- "$VIBISO" lines "$WORK/rec.h5" --segment-length 99999
expect_err_line "--segment-length: 99999 exceeds the 16000 samples" "segment-length message"
expect_exit 3 "missing log" -- "$VIBISO" lines "$WORK/none.h5"
expect_err_line "^vibiso: input error: .*none.h5" "missing log message"
finish
