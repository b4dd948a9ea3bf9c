#!/usr/bin/env bash
# End-to-end test of Hatonen et al. 2007, Remark 1 (non-square plants converge to the
# least-squares limit) on the built-in random-mimo-3x2 (3 sensors, 2 actuators, tones at 40 and
# 90 Hz): simulate -> identify -> synthesize (fdcb --law svd and reginv, adjoint) -> replay. At
# each tone the residual the replay measures is compared with the closed form from the TRUE plant
# (the log's /truth): e_inf = (I - G G^+) d. The identified model G' is not G, and the fixed
# point of the learning is L' e = 0, i.e. e in range(G')^perp: the residual the model leads to is
#   e' = (I - G (G'^H G)^-1 G'^H) d,
# which the measurement must meet to the noise (sensor noise 1e-3 V, 5 s fitted: ~2e-5 V), and
# the tolerance against the closed form is |e' - e_inf| (what the model error explains) plus
# that noise, at most 5 % of |d|. The phase law needs a square plant: refused, exit 4 / 2.
#   nonsquare_test.sh VIBISO SRC
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3

expect_exit 0 "random-mimo-3x2 is listed" -- "$VIBISO" simulate --list
grep -q "^random-mimo-3x2 " "$WORK/out" && pass || fail "simulate --list lacks random-mimo-3x2"
expect_exit 0 "simulate random-mimo-3x2" -- \
  "$VIBISO" -q simulate --scenario random-mimo-3x2 -o "$WORK/log.h5"
# The clear box separates the two tones (order 20: both at damping < 1e-6, the gap rule's
# threshold); OKID on this log takes the tones for plant and is unstable.
expect_exit 0 "identify random-mimo-3x2 (clear box)" -- \
  "$VIBISO" -q identify "$WORK/log.h5" --order 20 --damping-threshold auto -o "$WORK/model.h5"

design() {  # NAME FLAGS...
  local name="$1"; shift
  expect_exit 0 "synthesize $name" -- \
    "$VIBISO" --json synthesize "$WORK/model.h5" --frequencies 40,90 "$@" -o "$WORK/ff-$name.h5"
  cp "$WORK/out" "$WORK/syn-$name.json"
  expect_exit 0 "replay $name" -- \
    "$VIBISO" -q replay --model "$WORK/model.h5" --ff "$WORK/ff-$name.h5" --log "$WORK/log.h5" \
    -o "$WORK/rep-$name.h5"
}
design svd --method fdcb --law svd
design reginv --method fdcb --law reginv
# The adjoint law at the controlled frequencies (fdcb --law adjoint, L = b G^H): b = 0.15
# against lambda(G G^H) of 1.2-5.3 at the tones (contractions 0.2-0.82 per repetition). The
# time-domain adjoint method (--method adjoint) is bounded by the plant's resonance (eq. 8:
# b < 2.3e-3, lambda_max(G G^H) ~ 430 near 140 Hz) and predicts ~1300 periods here, more than
# the record; its prediction is still checked below.
design adjoint --method fdcb --law adjoint --adjoint-gain 0.15
expect_exit 0 "synthesize the time-domain adjoint" -- \
  "$VIBISO" --json synthesize "$WORK/model.h5" --frequencies 40,90 --method adjoint --period 100 \
  -o "$WORK/ff-adjoint-rc.h5"
cp "$WORK/out" "$WORK/syn-adjoint-rc.json"

expect_exit 0 "the prediction counts one direction outside range(G) at each tone" -- $PY - \
  "$WORK/syn-svd.json" "$WORK/syn-reginv.json" "$WORK/syn-adjoint.json" "$WORK/syn-adjoint-rc.json" <<'PYEOF'
import sys, json
for path in sys.argv[1:]:
    j = json.load(open(path))
    for p in j["prediction"]:
        assert p["outside_range"] == 1 and p["controlled_radius"] < 1, (path, p)
        assert abs(p["spectral_radius"] - 1) < 1e-9, (path, p)
notes = json.load(open(sys.argv[4]))["notes"]
assert any("eq. (8) holds on range(G) only" in n for n in notes), notes
assert not any("does not hold" in n for n in notes), notes
PYEOF

expect_exit 0 "residual at the tones = the least-squares limit (I - G G^+) d of the true plant" -- \
  $PY - "$WORK/log.h5" "$WORK" <<'PYEOF'
import sys, h5py, numpy as np
log, work = sys.argv[1], sys.argv[2]
F = [40.0, 90.0]
with h5py.File(log, "r") as f:
    p = f["truth/plant"]
    A, B, C, D = (p[k][()] for k in "ABCD")
    fs = f.attrs["sample_rate_hz"]
    dist = f["truth/disturbance"][()]

def G_true(hz):
    z = np.exp(2j * np.pi * hz / fs)
    return C @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B) + D

def phasors(y, seg):
    t = np.arange(y.shape[0])[seg] / fs
    basis = np.column_stack([np.cos(2 * np.pi * x * t) for x in F] +
                            [np.sin(2 * np.pi * x * t) for x in F] + [np.ones_like(t)])
    c = np.linalg.lstsq(basis, y[seg], rcond=None)[0]
    return c[:2] - 1j * c[2:4]          # tone x sensor, e^{i w t} convention

def model_response(name, hz):
    with h5py.File(f"{work}/ff-{name}.h5", "r") as f:
        q, m = 3, 2
        g = f["fdcb"]
        i = list(g["frequencies_hz"][()]).index(hz)
        return (g["plant_response_real"][()][i] + 1j * g["plant_response_imag"][()][i]).reshape(q, m)

last = slice(-5000, None)                 # the last 5 s
d = phasors(dist, last)
worst = 0
for name in ["svd", "reginv", "adjoint"]:
    with h5py.File(f"{work}/rep-{name}.h5", "r") as f:
        e = phasors(f["y"][()], last)
    for i, hz in enumerate(F):
        G, Gm = G_true(hz), model_response(name, hz)
        ls = d[i] - G @ np.linalg.pinv(G) @ d[i]                      # closed form, true plant
        oblique = d[i] - G @ np.linalg.solve(Gm.conj().T @ G, Gm.conj().T @ d[i])
        nd = np.linalg.norm(d[i])
        err, model_part = np.linalg.norm(e[i] - ls), np.linalg.norm(oblique - ls)
        noise = 1e-4                                                # 5 x the fit's noise
        print(f"{name} {hz:g} Hz: |d| {nd:.4f}, |e| {np.linalg.norm(e[i]):.4f}, LS limit "
              f"{np.linalg.norm(ls):.4f}, |e - LS| {err:.2e} (model error explains "
              f"{model_part:.2e}), |e - oblique| {np.linalg.norm(e[i] - oblique):.2e}")
        assert np.linalg.norm(ls) > 0.1 * nd, "the premise: a sizeable part outside range(G)"
        assert np.linalg.norm(e[i] - oblique) < noise + 1e-3 * nd, (name, hz)
        assert err < model_part + noise + 1e-3 * nd, (name, hz)
        assert err < 0.05 * nd, (name, hz)
        worst = max(worst, err / nd)
print(f"worst |e - (I - G G^+) d| / |d| = {worst:.2e}")
PYEOF
cat "$WORK/out"  # the figures

expect_exit 4 "the phase law needs a square plant" -- \
  "$VIBISO" synthesize "$WORK/model.h5" --method fdcb --frequencies 40,90 -o "$WORK/ff-phase.h5"
expect_err_line "square" "the phase law's one-line error names the square plant"
expect_no_file "$WORK/ff-phase.h5" "refused phase design"
finish
