#!/usr/bin/env bash
# End-to-end test of `vibiso lqff` (Hampton et al. 1992): Table I reproduced entry by entry, the
# Table I model's design (gains, poles, CARE residual, DC gain reduction, the Bode curves in the
# file read by h5py alone), every one of the five models, the replay on sdof-microgravity of
# LQR alone and LQR + preview feedforward, and bad input.
#   lqff_test.sh VIBISO SRC
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3

# --- Table I ----------------------------------------------------------------------------------
expect_exit 0 "lqff --table1 --json -o CSV" -- "$VIBISO" --json lqff --table1 -o "$WORK/table1.csv"
cp "$WORK/out" "$WORK/table1.json"
expect_exit 0 "Table I: 125 entries, each within 5e-7 of the printed value, W22 changes nothing" -- $PY - "$WORK/table1.json" "$WORK/table1.csv" <<'PYEOF'
import sys, json, csv
j = json.load(open(sys.argv[1]))
t = j["table1"]
assert len(t) == 125, len(t)
assert j["worst_relative_error"] < 5e-7, j["worst_relative_error"]
for e in t:
    assert abs(e["factor"] - e["paper"]) <= 5e-7 * e["paper"], e
    # The factor depends on W11 / W3 only (1 + (alpha/k)^2 W11/W3)^(-1/2), alpha/k = 50/3 ft/A.
    closed = (1 + (50 / 3) ** 2 * e["w11"] / e["w3"]) ** -0.5
    assert abs(e["factor"] - closed) <= 1e-12 * closed, (e, closed)
rows = [r for r in csv.reader(l for l in open(sys.argv[2]) if not l.startswith("#"))]
assert rows[0] == ["w3", "w11", "w22", "factor", "paper", "relative_error"], rows[0]
assert len(rows) == 126 and all(float(r[5]) < 5e-7 for r in rows[1:]), len(rows)
PYEOF

# --- the Table I model ------------------------------------------------------------------------
expect_exit 0 "lqff sdof (paper units, W11 = W22 = W3 = 1)" -- \
  "$VIBISO" --json lqff --plant-model sdof --paper-units --w11 1 --w22 1 --w3 1 -o "$WORK/sdof.h5"
cp "$WORK/out" "$WORK/sdof.json"
expect_exit 0 "sdof design: Table I's 5.989229e-2, residual, stable poles; the file by h5py" -- $PY - "$WORK/sdof.json" "$WORK/sdof.h5" <<'PYEOF'
import sys, json, h5py, numpy as np
j = json.load(open(sys.argv[1]))
assert abs(j["dc_gain_reduction"] - 5.989229e-2) < 5e-9, j["dc_gain_reduction"]
assert j["relative_residual"] < 1e-12 and j["eigenvector_difference"] < 1e-9, j
assert all(p[0] < 0 for p in j["closed_loop_poles"]), j["closed_loop_poles"]
assert all(np.hypot(*p) < 1 for p in j["sampled_poles"]), j["sampled_poles"]
f = h5py.File(sys.argv[2], "r")
assert f.attrs["schema"] == "vibiso.ff" and f.attrs["method"] == "lqff"
g = f["lqff"]
A, B, W1, W3, P, K = (g[k][()] for k in ("A", "B", "W1", "W3", "P", "K"))
# The CARE (eq. 33) holds for the stored P and K = W3^-1 B' P (u = -K x).
res = A.T @ P + P @ A - P @ B @ np.linalg.solve(W3, B.T @ P) + W1
assert np.linalg.norm(res) < 1e-10 * np.linalg.norm(P), np.linalg.norm(res)
assert np.allclose(K, np.linalg.solve(W3, B.T @ P), rtol=1e-12)
assert np.allclose(K.ravel(), j["K"], rtol=1e-12)
# eq. (41): Kf_0 = W3^-1 B' Abar^-T P.
Ab = A - B @ K
assert np.allclose(g["Kf_0"][()], np.linalg.solve(W3, B.T @ np.linalg.solve(Ab.T, P)), rtol=1e-10)
b = g["bode"]
fr, lqr, ff = b["frequency_hz"][()], b["lqr"][()], b["lqr_ff"][()]
assert len(fr) == 200 and abs(fr[0] - 1e-4) < 1e-12 and abs(fr[-1] - 10) < 1e-9
# Low frequencies: the feedforward lowers the gain by Table I's factor.
assert abs(ff[0] / lqr[0] - 5.989229e-2) < 1e-4, ff[0] / lqr[0]
assert set(g.attrs["state_names"]) and g["implementation/L"].shape == (2, 2)
PYEOF

for m in sdof sdof-relative sdof-accel two-mass-accel two-mass-loadcell; do
  expect_exit 0 "lqff --plant-model $m (default weights)" -- "$VIBISO" -q lqff --plant-model "$m" -o "$WORK/m-$m.h5"
done
expect_exit 0 "lqff --derivatives 2 writes Kf_0..Kf_2" -- \
  "$VIBISO" -q lqff --plant-model sdof --derivatives 2 -o "$WORK/r2.h5"
expect_exit 0 "the R = 2 file holds three feedforward gains" -- $PY -c "
import h5py
g = h5py.File('$WORK/r2.h5', 'r')['lqff']
assert g.attrs['derivatives'] == 2 and all('Kf_%d' % r in g for r in range(3))
assert g['implementation/g'].shape == (3,)
"

# --- replay on sdof-microgravity -------------------------------------------------------------
expect_exit 0 "simulate sdof-microgravity (600 s)" -- \
  "$VIBISO" -q simulate --scenario sdof-microgravity --duration 600 -o "$WORK/micro.h5"
before=$(sha256sum "$WORK/micro.h5")
W=(--rho 1e3 --w11 1e-3 --w22 0)
expect_exit 0 "lqff sdof-accel, LQR alone" -- \
  "$VIBISO" -q lqff --plant-model sdof-accel --log "$WORK/micro.h5" "${W[@]}" --feedback-only -o "$WORK/lqr.h5"
expect_exit 0 "lqff sdof-accel, LQR + feedforward" -- \
  "$VIBISO" -q lqff --plant-model sdof-accel --log "$WORK/micro.h5" "${W[@]}" -o "$WORK/lqff.h5"
expect_exit 0 "lqff sdof-accel --discrete, LQR alone" -- \
  "$VIBISO" -q lqff --plant-model sdof-accel --log "$WORK/micro.h5" "${W[@]}" --discrete --feedback-only -o "$WORK/dlqr.h5"
# With the feedforward the acceleration rises ~40 dB above the passive mount's at once: the
# divergence margin is widened so that the run is measured rather than stopped.
for d in lqr lqff dlqr; do
  expect_exit 0 "replay $d (no model file)" -- \
    "$VIBISO" --json replay --ff "$WORK/$d.h5" --log "$WORK/micro.h5" --tones 0.1,1,3.2,8.5 \
    --divergence-db 80 -o "$WORK/$d-rep.h5"
  cp "$WORK/out" "$WORK/$d-rep.json"
done
expect_exit 0 "LQR isolates the experiment; the eq. 41 feedforward makes it follow the wall" -- $PY - "$WORK" <<'PYEOF'
import sys, json, h5py, numpy as np
w = sys.argv[1]
att = {}
for d in ("lqr", "lqff", "dlqr"):
    j = json.load(open(f"{w}/{d}-rep.json"))
    assert j["status"] == "ok" and j["method"] == "lqff", j["status"]
    att[d] = j["sensors"]["experiment_acceleration"]["attenuation_db"]
# The LQR feedback with acceleration weighting takes the acceleration down to the noise.
assert att["lqr"] > 10 and att["dlqr"] > 10, att
# The proportional preview term assumes the wall acceleration constant; a relative-state design
# then follows it (a constant d'' is met only by x'' = d''), which undoes the isolation.
assert att["lqff"] < att["lqr"] - 10, att
# The design file's Bode curves say the same: above the closed-loop poles, LQR + ff is near 1.
b = h5py.File(f"{w}/lqff.h5", "r")["lqff/bode"]
f, lqr, ff = b["frequency_hz"][()], b["lqr"][()], b["lqr_ff"][()]
i = np.argmin(abs(f - 1.0))
assert ff[i] > 10 * lqr[i], (ff[i], lqr[i])
r = h5py.File(f"{w}/lqr-rep.h5", "r")
assert r["u"].shape[1] == 1 and np.all(np.isfinite(r["y"][()]))
PYEOF
expect_exit 0 "the log is unchanged" -- bash -c "[[ \"\$(sha256sum '$WORK/micro.h5')\" == '$before' ]]"

# --- bad input --------------------------------------------------------------------------------
expect_exit 2 "unknown --plant-model" -- "$VIBISO" lqff --plant-model nosuch -o "$WORK/bad.h5"
expect_err_line "sdof-accel" "one line naming sdof-accel"
expect_exit 2 "--w3 0" -- "$VIBISO" lqff --plant-model sdof --w3 0 -o "$WORK/bad.h5"
expect_err_line "--w3" "one line naming --w3"
expect_exit 2 "--derivatives -1" -- "$VIBISO" lqff --plant-model sdof --derivatives -1 -o "$WORK/bad.h5"
expect_err_line "--derivatives" "one line naming --derivatives"
expect_exit 2 "--discrete --derivatives 1" -- "$VIBISO" lqff --plant-model sdof --discrete --derivatives 1 -o "$WORK/bad.h5"
expect_err_line "--derivatives" "one line naming --derivatives"
expect_exit 2 "--w1 with the wrong count" -- "$VIBISO" lqff --plant-model sdof-accel --w1 1,2 -o "$WORK/bad.h5"
expect_err_line "--w1" "one line naming --w1"
expect_exit 2 "unknown --param" -- "$VIBISO" lqff --plant-model sdof --param nosuch=1 -o "$WORK/bad.h5"
expect_err_line "nosuch" "one line naming nosuch"
expect_exit 2 "no -o" -- "$VIBISO" lqff --plant-model sdof
expect_err_line "-o" "one line naming -o"
expect_exit 4 "a continuous design too fast for 50 Hz" -- \
  "$VIBISO" lqff --plant-model sdof-accel --rho 1e6 --w11 1e-6 --w22 0 --fs 50 -o "$WORK/bad.h5"
expect_err_line "--discrete" "one line naming --discrete"
expect_exit 0 "simulate without the wall accelerometer" -- \
  "$VIBISO" -q simulate --scenario sdof-microgravity --duration 20 --set reference.type=none -o "$WORK/nox.h5"
expect_exit 3 "replay lqff on a log without /x" -- \
  "$VIBISO" replay --ff "$WORK/lqr.h5" --log "$WORK/nox.h5" -o "$WORK/bad.h5"
expect_err_line "reference" "one line naming reference"
expect_exit 5 "-o names the --log" -- \
  "$VIBISO" lqff --plant-model sdof-accel --log "$WORK/micro.h5" -o "$WORK/micro.h5"
expect_no_file "$WORK/bad.h5" "no partial design or replay file"
expect_exit 0 "the log is still unchanged" -- bash -c "[[ \"\$(sha256sum '$WORK/micro.h5')\" == '$before' ]]"

finish
