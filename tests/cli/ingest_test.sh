#!/usr/bin/env bash
# End-to-end tests of `vibiso ingest`: real DaISy / CWRU files, formats, options, and every bad
# input: one stderr line naming the file (and line/column), the documented exit code, no output.
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3
DATA="$SRC/data"
SHARED="$SRC/../shared/data/external"
CD="$DATA/daisy_cd_player_arm.dat"
CWRU="$DATA/cwru_130_de_fe_first2000.csv"

# json_get FILE EXPR: evaluates EXPR on the JSON object `j` read from FILE.
json_get() { "$PY" -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"; }
# h5_get FILE EXPR: evaluates EXPR on the h5py File `f`.
h5_get() { "$PY" -c "import h5py,sys; f=h5py.File(sys.argv[1],'r'); print($2)" "$1"; }
check_eq() { if [[ "$1" == "$2" ]]; then pass; else fail "$3: got '$1', expected '$2'"; fi; }

# ---- real recordings ------------------------------------------------------------------------
expect_exit 0 "cd-player arm" -- "$VIBISO" --json ingest "$CD" --fs 1 --inputs 1,2 --outputs 3-4 -o "$WORK/cd.h5"
cp "$WORK/out" "$WORK/cd.json"
check_eq "$(json_get "$WORK/cd.json" "j['n_samples'], len(j['channels']['u']), len(j['channels']['y']), j['sample_rate_hz']")" \
  "2048 2 2 1.0" "cd-player arm summary"
check_eq "$(json_get "$WORK/cd.json" "j['bytes_read'], j['input_sha256'][:12]")" "141312 a2ef4bf51c31" "cd-player arm bytes and sha256"
check_eq "$(h5_get "$WORK/cd.h5" "f['u'].shape, f['y'].shape, list(f['y'].attrs['channel_names'])")" \
  "(2048, 2) (2048, 2) ['y1', 'y2']" "cd-player arm datasets"
# Values equal numpy's own parse of the text, exactly.
check_eq "$("$PY" -c "
import h5py, numpy as np, sys
d = np.loadtxt(sys.argv[1]); f = h5py.File(sys.argv[2], 'r')
print(np.array_equal(f['u'][:], d[:, :2]) and np.array_equal(f['y'][:], d[:, 2:]))" "$CD" "$WORK/cd.h5")" \
  "True" "cd-player arm values equal numpy.loadtxt"

expect_exit 0 "CWRU output-only" -- "$VIBISO" ingest "$CWRU" --fs 12000 --inputs none --outputs de_accel,fe_accel --units g -o "$WORK/cwru.h5" --quiet
check_eq "$(h5_get "$WORK/cwru.h5" "f['u'].shape, f['y'].shape, list(f['y'].attrs['units']), f.attrs['sample_rate_hz']")" \
  "(2000, 0) (2000, 2) ['g', 'g'] 12000.0" "CWRU datasets"
check_eq "$(h5_get "$WORK/cwru.h5" "'--fs 12000' in f.attrs['command_line'] and 'outputs = \"de_accel,fe_accel\"' in f.attrs['options']")" \
  "True" "CWRU provenance"

for f in daisy-dryer/dryer.dat daisy-mechanical-siso/robot_arm.dat daisy-mechanical-siso/flutter.dat; do
  [[ -f "$SHARED/$f" ]] || continue
  expect_exit 0 "shared $f" -- "$VIBISO" ingest "$SHARED/$f" --fs 1 --inputs 1 --outputs 2 -o "$WORK/siso.h5"
  rm -f "$WORK/siso.h5"
done

# ---- options --------------------------------------------------------------------------------
printf 'u;y1;y2;x\r\n1;2;3;4\r\n5;6;7;8\r\n\r\n' >"$WORK/semi.csv"
expect_exit 0 "semicolon CSV with reference and group units" -- "$VIBISO" ingest "$WORK/semi.csv" --fs 10 \
  --inputs u --outputs y1,y2 --reference x --input-units V --output-units m/s^2,m --reference-units N -o "$WORK/semi.h5"
check_eq "$(h5_get "$WORK/semi.h5" "list(f['u'].attrs['units']) + list(f['y'].attrs['units']) + list(f['x'].attrs['units']), f['x'][1,0]")" \
  "['V', 'm/s^2', 'm', 'N'] 8.0" "units and reference"
printf '1 2\n3 4\n' >"$WORK/num.dat"
expect_exit 0 "--header yes takes the numeric first row as names" -- "$VIBISO" ingest "$WORK/num.dat" --fs 1 --header yes --inputs 1 --outputs 2 -o "$WORK/hy.h5"
check_eq "$(h5_get "$WORK/hy.h5" "f['y'].shape, list(f['y'].attrs['channel_names'])")" "(1, 1) ['2']" "--header yes"
expect_exit 0 "--delimiter whitespace" -- "$VIBISO" ingest "$WORK/num.dat" --fs 1 --delimiter whitespace --inputs none --outputs 1-2 -o "$WORK/ws.h5"
expect_exit 2 "bad --delimiter" -- "$VIBISO" ingest "$WORK/num.dat" --fs 1 --delimiter pipe --inputs none --outputs 1 -o "$WORK/bd.h5"
expect_err_line "usage error: --delimiter: expected auto, comma, semicolon, tab or whitespace" "bad --delimiter message"
expect_no_file "$WORK/bd.h5" "bad --delimiter"

# ---- .mat (v5, written here without scipy) and WAV (stdlib wave) ---------------------------
"$PY" - "$WORK/rec.mat" <<'EOF'
import struct, sys
def elem(t, payload):
    pad = (-len(payload)) % 8
    return struct.pack('<II', t, len(payload)) + payload + b'\0' * pad
def matrix(name, rows, cols, values):  # column-major doubles
    body = elem(6, struct.pack('<II', 6, 0)) + elem(5, struct.pack('<ii', rows, cols))
    body += elem(1, name.encode()) + elem(9, struct.pack('<%dd' % len(values), *values))
    return elem(14, body)
head = b'MATLAB 5.0 MAT-file, written by tests/cli/ingest_test.sh'.ljust(116) + b'\0' * 8
head += struct.pack('<H', 0x0100) + b'IM'
u = [0.5 * k for k in range(100)]
y = [(-1) ** k * 0.25 * k for k in range(100)] + [1e-3 * k for k in range(100)]
with open(sys.argv[1], 'wb') as f:
    f.write(head + matrix('drive', 100, 1, u) + matrix('acc', 100, 2, y) + matrix('Fs', 1, 1, [250.0]))
EOF
expect_exit 0 ".mat with --fs from a variable" -- "$VIBISO" ingest "$WORK/rec.mat" --fs Fs --inputs drive --outputs acc:2 -o "$WORK/mat.h5"
check_eq "$(h5_get "$WORK/mat.h5" "f['y'].shape, list(f['y'].attrs['channel_names']), f['y'][99,0], f['u'][3,0], f.attrs['sample_rate_hz']")" \
  "(100, 1) ['acc_2'] 0.099 1.5 250.0" ".mat values"
expect_exit 2 "unknown .mat variable" -- "$VIBISO" ingest "$WORK/rec.mat" --fs 250 --inputs none --outputs accel -o "$WORK/mv.h5"
expect_err_line "usage error: .*rec.mat: --outputs: no variable 'accel'; the file has: drive \(100x1 double\), acc \(100x2 double\), Fs \(1x1 double\)" "unknown .mat variable message"
expect_no_file "$WORK/mv.h5" "unknown .mat variable"

"$PY" - "$WORK/rec.wav" <<'EOF'
import struct, sys, wave
w = wave.open(sys.argv[1], 'wb'); w.setnchannels(2); w.setsampwidth(2); w.setframerate(8000)
w.writeframes(b''.join(struct.pack('<hh', k, -k) for k in range(-500, 500))); w.close()
EOF
expect_exit 0 "WAV, fs from the file" -- "$VIBISO" ingest "$WORK/rec.wav" --inputs 1 --outputs 2 -o "$WORK/wav.h5"
check_eq "$(h5_get "$WORK/wav.h5" "f.attrs['sample_rate_hz'], f['u'][0,0], f['y'][0,0]")" "8000.0 -0.0152587890625 0.0152587890625" "WAV values"
expect_exit 2 "WAV fs mismatch" -- "$VIBISO" ingest "$WORK/rec.wav" --fs 44100 --inputs 1 --outputs 2 -o "$WORK/wf.h5"
expect_err_line "usage error: --fs 44100 disagrees with the sample rate of .*rec.wav \(8000 Hz\)" "WAV fs mismatch message"
expect_no_file "$WORK/wf.h5" "WAV fs mismatch"

# ---- DAQ exports: ';', time column, "name [unit]" headers, comment preamble ------------------
"$PY" - "$WORK/daq.csv" "$WORK/daq_gap.csv" "$WORK/daq_dc.csv" <<'EOF'
import math, sys
def write(path, times, decimal_comma=False):
    with open(path, 'w') as f:
        f.write('# exported by DAQ-Studio 4.2\n# channels: 2, rate 2 kHz\n')
        f.write('time [s];geo1 [mV];piezo1 [V]\n')
        for t in times:
            row = '%.6f;%.6f;%.6f' % (t, 2 + math.sin(2 * math.pi * 50 * t), 0.1 * math.cos(2 * math.pi * 50 * t))
            f.write((row.replace('.', ',') if decimal_comma else row) + '\n')
times = [k / 2000 for k in range(4000)]
write(sys.argv[1], times)
write(sys.argv[2], times[:1000] + [t + 0.01 for t in times[1000:]])  # 20 missing samples after row 1000
write(sys.argv[3], times, decimal_comma=True)
EOF
expect_exit 0 "DAQ export with a time column" -- "$VIBISO" --json ingest "$WORK/daq.csv" --time-column time --inputs none \
  --outputs geo1,piezo1 -o "$WORK/daq.h5"
cp "$WORK/out" "$WORK/daq.json"
check_eq "$(json_get "$WORK/daq.json" "j['sample_rate_hz'], j['n_samples'], j['time']['column'], j['time']['gaps']['count'], j['time']['resampled']")" \
  "2000.0 4000 1 ('time [s]') 0 False" "DAQ export summary"
"$VIBISO" --json info "$WORK/daq.h5" >"$WORK/daq_info.json" 2>"$WORK/err" || fail "info on the DAQ log: $(cat "$WORK/err")"
check_eq "$(json_get "$WORK/daq_info.json" "j['sample_rate_hz'], j['n_samples'], [(c['name'], c['unit']) for s in j['series'] if s['path'] == '/y' for c in s['channels']]")" \
  "2000.0 4000 [('geo1', 'mV'), ('piezo1', 'V')]" "DAQ log: rate, names, units in vibiso info"
expect_exit 0 "decimal-comma DAQ export" -- "$VIBISO" --json ingest "$WORK/daq_dc.csv" --decimal-comma --time-column "time [s]" \
  --inputs none --outputs "geo1 [mV],piezo1" --resample -o "$WORK/daq_dc.h5"
check_eq "$(json_get "$WORK/out" "j['sample_rate_hz'], j['n_samples'], j['time']['resampled']")" "2000.0 4000 True" "decimal-comma DAQ export summary"
check_eq "$(h5_get "$WORK/daq_dc.h5" "bool((abs(f['y'][:] - h5py.File('$WORK/daq.h5','r')['y'][:]) < 1e-12).all())")" \
  "True" "decimal-comma export, resampled on its own grid, equals the dotted one"

expect_exit 3 "DAQ export with a gap" -- "$VIBISO" ingest "$WORK/daq_gap.csv" --time-column time --inputs none \
  --outputs geo1,piezo1 -o "$WORK/daq_gap.h5"
expect_err_line "^vibiso: input error: .*daq_gap.csv: time column 1 \('time \[s\]'\): gap of 0.0105 s .*at line 1004; .*--allow-gaps" "gap message"
expect_no_file "$WORK/daq_gap.h5" "gap"
expect_exit 0 "DAQ export with a gap, --allow-gaps" -- "$VIBISO" --json ingest "$WORK/daq_gap.csv" --time-column time --allow-gaps \
  --inputs none --outputs geo1,piezo1 -o "$WORK/daq_gap.h5"
check_eq "$(json_get "$WORK/out" "j['time']['gaps']['count'], j['time']['gaps']['first_line'], j['n_samples']")" "1 1004 4000" "--allow-gaps summary"

expect_exit 2 "--fs disagreeing with the time column" -- "$VIBISO" ingest "$WORK/daq.csv" --fs 2048 --time-column time \
  --inputs none --outputs geo1 -o "$WORK/daq_fs.h5"
expect_err_line "^vibiso: usage error: --fs 2048 disagrees with --time-column time \(1 / median step = 2000 Hz\)" "fs disagreement message"
expect_no_file "$WORK/daq_fs.h5" "fs disagreement"
expect_exit 0 "--fs agreeing with the time column" -- "$VIBISO" ingest "$WORK/daq.csv" --fs 2000 --time-column time \
  --inputs none --outputs geo1 --quiet -o "$WORK/daq_fs.h5"

printf 'Logger v2 banner line\ntime [ms]\tdrive end [g]\tfan end [g]\n0\t1\t2\n0,5\t3\t4\n1\t5\t6\n' >"$WORK/tab.txt"
expect_exit 0 "tab file, spaced names, skipped banner, ms time" -- "$VIBISO" --json ingest "$WORK/tab.txt" --skip-rows 1 \
  --decimal-comma --time-column time --inputs "drive end" --outputs "fan end [g]" -o "$WORK/tab.h5"
check_eq "$(json_get "$WORK/out" "j['sample_rate_hz'], j['channels']['u'][0]['name'], j['channels']['y'][0]['unit'], j['format_detail']")" \
  "2000.0 drive end g tab-separated text, header, 3 columns" "tab file summary"
expect_exit 2 "time column with a non-time unit" -- "$VIBISO" ingest "$WORK/daq.csv" --time-column geo1 --inputs none \
  --outputs piezo1 -o "$WORK/daq_u.h5"
expect_err_line "usage error: .*--time-column: column 2 \('geo1 \[mV\]'\) has the unit 'mV', not a time" "non-time unit message"
expect_exit 2 "--decimal-comma with --delimiter comma" -- "$VIBISO" ingest "$WORK/daq.csv" --decimal-comma --delimiter comma \
  --fs 1 --inputs none --outputs 2 -o "$WORK/daq_c.h5"
expect_err_line "usage error: --decimal-comma: needs a delimiter other than comma" "decimal comma delimiter message"

# --resample equals numpy.interp on the grid t0 + k / fs, across blocks of 7 rows and over a gap.
"$PY" - "$WORK/jit.csv" <<'EOF'
import math, random, sys
rnd = random.Random(4); t = [3.0]
for k in range(499):
    t.append(t[-1] + 0.001 * (1 + rnd.uniform(-0.3, 0.3)) * (4 if k == 250 else 1))
with open(sys.argv[1], 'w') as f:
    f.write('# jittered clock\ntime [s];a [V];b [V]\n')
    for x in t: f.write('%.17g;%.17g;%.17g\n' % (x, math.sin(40 * x), x * x))
EOF
expect_exit 0 "--resample of a jittered record with a gap" -- "$VIBISO" --json ingest "$WORK/jit.csv" --time-column time --allow-gaps \
  --resample --chunk-rows 7 --inputs a --outputs b -o "$WORK/jit.h5"
check_eq "$("$PY" -c "
import h5py, json, numpy as np, sys
d = np.loadtxt(sys.argv[1], delimiter=';', skiprows=2); fs = json.load(open(sys.argv[3]))['sample_rate_hz']
f = h5py.File(sys.argv[2], 'r'); t = d[:, 0]
tg = t[0] + np.arange(f['y'].shape[0]) / fs
n_want = int(np.floor((t[-1] - t[0]) * fs + 1e-9)) + 1
ok = f['y'].shape[0] == n_want and np.allclose(f['u'][:, 0], np.interp(tg, t, d[:, 1]), rtol=0, atol=1e-12) \
     and np.allclose(f['y'][:, 0], np.interp(tg, t, d[:, 2]), rtol=0, atol=1e-12)
print(ok)" "$WORK/jit.csv" "$WORK/jit.h5" "$WORK/out")" "True" "--resample equals numpy.interp"

# ---- bad input: exit 3, one line naming file, line and column, no output -------------------
bad() {  # bad NAME CONTENT PATTERN [extra ingest args...]
  local name="$1" content="$2" pat="$3"; shift 3
  printf "$content" >"$WORK/$name"
  expect_exit 3 "$name" -- "$VIBISO" ingest "$WORK/$name" --fs 100 --inputs 1 --outputs 2 -o "$WORK/$name.h5" "$@"
  expect_err_line "^vibiso: input error: .*$name: $pat" "$name message"
  expect_no_file "$WORK/$name.h5" "$name"
}
bad empty.csv '' 'empty file'
bad header_only.csv 'u,y\n' 'header only, no data rows'
bad ragged.csv 'u,y\n1,2\n3,4,5\n' 'line 3 has 3 fields, expected 2'
bad text.csv 'u,y\n1,2\n3,abc\n' "line 3, column 2 \\('y'\\): not a number: 'abc'"
bad nan.dat '1 2\n3 nan\n' "line 2, column 2: NaN is not allowed"
bad inf.csv '1,2\n-Inf,4\n' "line 2, column 1: Inf is not allowed"
bad fake.mat '1 2\n' 'not a MATLAB v5/v7.3 MAT-file'
expect_exit 3 "missing file" -- "$VIBISO" ingest "$WORK/nope.csv" --fs 1 --inputs 1 --outputs 2 -o "$WORK/nope.h5"
expect_err_line "input error: .*nope.csv: cannot open: No such file or directory" "missing file message"
expect_no_file "$WORK/nope.h5" "missing file"

# A bad line far into a long file: the partial temporary must be gone too.
awk 'BEGIN { print "u,y"; for (k = 0; k < 300000; k++) printf "%.6f,%.9g\n", k / 7, sin(k) } END { print "1,zz" }' </dev/null >"$WORK/long.csv"
expect_exit 3 "bad last line of a long file" -- "$VIBISO" ingest "$WORK/long.csv" --fs 1000 --inputs u --outputs y -o "$WORK/long.h5"
expect_err_line "long.csv: line 300002, column 2 \('y'\): not a number: 'zz'" "bad last line message"
expect_no_file "$WORK/long.h5" "bad last line"

# ---- usage errors: exit 2 -------------------------------------------------------------------
expect_exit 2 "unknown column" -- "$VIBISO" ingest "$CWRU" --fs 12000 --inputs none --outputs ba_accel -o "$WORK/uc.h5"
expect_err_line "usage error: .*cwru_130_de_fe_first2000.csv: --outputs: no column 'ba_accel'; available: 1 'de_accel', 2 'fe_accel'" "unknown column message"
expect_no_file "$WORK/uc.h5" "unknown column"
expect_exit 2 "index out of range" -- "$VIBISO" ingest "$CD" --fs 1 --inputs 1 --outputs 5 -o "$WORK/ix.h5"
expect_err_line "usage error: .*--outputs: column 5 is out of range; the file has 4 columns and no header" "index out of range message"
expect_exit 2 "missing --fs" -- "$VIBISO" ingest "$CD" --inputs 1,2 --outputs 3,4 -o "$WORK/nf.h5"
expect_err_line "usage error: --fs: required for text input" "missing --fs message"
expect_no_file "$WORK/nf.h5" "missing --fs"
expect_exit 2 "zero --fs" -- "$VIBISO" ingest "$CD" --fs 0 --inputs 1,2 --outputs 3,4 -o "$WORK/zf.h5"
expect_err_line "usage error: --fs: expected a positive sample rate in Hz, got '0'" "zero --fs message"
expect_exit 2 "column in inputs and outputs" -- "$VIBISO" ingest "$CD" --fs 1 --inputs 1,2 --outputs 2-4 -o "$WORK/dc.h5"
expect_err_line "usage error: .*column 2 is selected twice \(--inputs and --outputs\)" "duplicate column message"
expect_no_file "$WORK/dc.h5" "duplicate column"
expect_exit 2 "same column twice" -- "$VIBISO" ingest "$CD" --fs 1 --inputs none --outputs 3,3 -o "$WORK/d2.h5"
expect_err_line "usage error: .*column 3 is selected twice \(in --outputs\)" "same column twice message"
expect_exit 2 "missing --outputs" -- "$VIBISO" ingest "$CD" --fs 1 --inputs 1 -o "$WORK/mo.h5"
expect_err_line "usage error: ingest: --outputs is required" "missing --outputs message"
expect_exit 2 "units count" -- "$VIBISO" ingest "$CD" --fs 1 --inputs 1,2 --outputs 3,4 --output-units V,V,V -o "$WORK/un.h5"
expect_err_line "usage error: --output-units: 3 units given for 2 channels" "units count message"

# ---- output errors: exit 5, input untouched -------------------------------------------------
cp "$CD" "$WORK/copy.dat"
expect_exit 5 "output is the input" -- "$VIBISO" ingest "$WORK/copy.dat" --fs 1 --inputs 1 --outputs 2 -o "$WORK/copy.dat"
expect_err_line "output error: .*copy.dat: output path is the same file as input" "output is the input message"
ln -s "$WORK/copy.dat" "$WORK/alias.h5"
expect_exit 5 "output is the input via a symlink" -- "$VIBISO" ingest "$WORK/copy.dat" --fs 1 --inputs 1 --outputs 2 -o "$WORK/alias.h5"
expect_err_line "output error: .*alias.h5: output path is the same file as input" "symlink message"
if cmp -s "$CD" "$WORK/copy.dat"; then pass; else fail "input was modified"; fi
expect_exit 5 "output directory missing" -- "$VIBISO" ingest "$CD" --fs 1 --inputs 1 --outputs 2 -o "$WORK/no/such/dir/x.h5"
expect_err_line "output error: .*does not exist" "output directory message"

# The text summary is informational: on stderr, silenced by --quiet; stdout stays empty.
"$VIBISO" ingest "$SRC/data/daisy_dryer.dat" --fs 1 --inputs 1 --outputs 2 -o "$WORK/sum.h5" \
  >"$WORK/out" 2>"$WORK/err"
[[ ! -s "$WORK/out" ]] && pass || fail "ingest summary: stdout not empty: $(head -c 200 "$WORK/out")"
grep -q "1000 rows" "$WORK/err" && pass || fail "ingest summary: not on stderr: $(head -c 200 "$WORK/err")"
"$VIBISO" --quiet ingest "$SRC/data/daisy_dryer.dat" --fs 1 --inputs 1 --outputs 2 -o "$WORK/sum2.h5" \
  >"$WORK/out" 2>"$WORK/err"
[[ ! -s "$WORK/out" && ! -s "$WORK/err" ]] && pass || fail "ingest --quiet: printed something"

finish
