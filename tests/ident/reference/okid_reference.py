#!/usr/bin/python3
"""Independent OKID/ERA reference values for tests/ident/okid_test.cc.

Regenerate (from the repository root):

    /usr/bin/python3 tests/ident/reference/okid_reference.py

Optional different-algorithm check (needs GNU Octave with the control package; not used by the
C++ tests): run `octave-cli tests/ident/reference/okid_octave.m` first, which writes
okid_moen4_<name>.txt beside this script, then

    /usr/bin/python3 tests/ident/reference/okid_reference.py --compare-octave

prints how OKID/ERA and MOESP/N4SID (moen4, SLICOT) agree on the same data at the same order
(eigenvalues, simulation fit, frequency response); docs/algorithms-okid.md quotes the output.

It reads the DaISy excerpts data/daisy_cd_player_arm.dat and data/daisy_dryer.dat, removes each
column's mean, runs OKID/ERA at the fixed options in CASES below and writes
tests/ident/reference/okid_<name>.txt (singular values of H(0), eigenvalues of the identified A,
the first Markov parameters, the regression residual RMS and the automatically chosen order).

Written from the equations of Juang, Phan, Horta & Longman (1993), in their sign convention
(observer gain M, Abar = A + M C, Ybar_i = [C Abar^(i-1) (B + M D), -C Abar^(i-1) M]), not from
vibiso's C++ (which uses K = -M): the two agree only if both sign bookkeepings are right.
Plain numpy: the regression by numpy.linalg.lstsq (SVD based) on the full data matrix, the
Hankel SVD by numpy.linalg.svd.

File format: one quantity per line, "name v1 v2 ...", numbers with 17 significant digits.
Markov parameters are flattened row-major, Y_0 first. Eigenvalues as re im pairs.
"""

import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))

# name, data file, input columns, output columns, observer order p, Hankel block rows alpha and
# columns beta, model order n, number of Markov parameters written (Y_0 .. Y_{n_markov-1}).
CASES = [
    ("cd_player", "data/daisy_cd_player_arm.dat", [0, 1], [2, 3], 5, 15, 15, 8, 12),
    ("dryer", "data/daisy_dryer.dat", [0], [1], 5, 15, 15, 4, 12),
]
SV_FLOOR = 1e-8


def observer_markov(u, y, p):
    """Least squares y(k) = D u(k) + sum_i Ybar_i v(k-i), v = [u; y], k = p .. N-1.

    Returns D (q x m), Ybar (list of p arrays q x (m + q)) and the residual RMS per output.
    """
    n, m = u.shape
    q = y.shape[1]
    rows = []
    for k in range(p, n):
        parts = [u[k]]
        for i in range(1, p + 1):
            parts.append(u[k - i])
            parts.append(y[k - i])
        rows.append(np.concatenate(parts))
    phi = np.array(rows)
    target = y[p:]
    theta, _, rank, _ = np.linalg.lstsq(phi, target, rcond=None)
    assert rank == phi.shape[1], "regressor is rank deficient"
    residual = target - phi @ theta
    coeff = theta.T  # q x (m + p (m + q)), multiplies the regressor
    d = coeff[:, :m]
    ybar = [coeff[:, m + i * (m + q): m + (i + 1) * (m + q)] for i in range(p)]
    return d, ybar, np.sqrt(np.mean(residual ** 2, axis=0))


def system_markov(d, ybar, m, last):
    """Juang's recursions. With Ybar_i = [Ybar1_i, -Ybar2_i]:
    Y_k = Ybar1_k - sum_{i=1..k} Ybar2_i Y_{k-i}                (Y_0 = D)
    Yo_k = Ybar2_k - sum_{i=1..k-1} Ybar2_i Yo_{k-i}            (Yo_k = C A^(k-1) M)
    with Ybar_i = 0 beyond the observer order.
    """
    p = len(ybar)
    q = d.shape[0]
    ybar1 = [b[:, :m] for b in ybar]
    ybar2 = [-b[:, m:] for b in ybar]
    markov = [d]
    gain = [None]  # gain[k] = Yo_k, index 0 unused
    for k in range(1, last + 1):
        yk = ybar1[k - 1].copy() if k <= p else np.zeros((q, m))
        gk = ybar2[k - 1].copy() if k <= p else np.zeros((q, q))
        for i in range(1, min(k, p) + 1):
            yk -= ybar2[i - 1] @ markov[k - i]
            if i < k:
                gk -= ybar2[i - 1] @ gain[k - i]
        markov.append(yk)
        gain.append(gk)
    return markov, gain


def era(markov, gain, m, alpha, beta, n):
    """ERA on [Y_k, Yo_k]; returns A, B, C, M (Juang's gain) and the singular values of H(0)."""
    q = markov[0].shape[0]
    blocks = [None] + [np.hstack([markov[k], gain[k]]) for k in range(1, len(markov))]
    h0 = np.block([[blocks[i + j + 1] for j in range(beta)] for i in range(alpha)])
    h1 = np.block([[blocks[i + j + 2] for j in range(beta)] for i in range(alpha)])
    uu, s, vt = np.linalg.svd(h0, full_matrices=False)
    un, sn, vn = uu[:, :n], s[:n], vt[:n].T
    s_half_inv = np.diag(1.0 / np.sqrt(sn))
    a = s_half_inv @ un.T @ h1 @ vn @ s_half_inv
    ctr = np.diag(np.sqrt(sn)) @ vn.T
    obs = un @ np.diag(np.sqrt(sn))
    return a, ctr[:, :m], obs[:q, :], ctr[:, m:m + q], s


def automatic_order(s, bound):
    """Largest log10(s_i / s_{i+1}) over i <= min(bound, len - 1) with s_i > SV_FLOOR s_1 (the
    successor floored at SV_FLOOR s_1)."""
    floor = SV_FLOOR * s[0]
    limit = min(int(np.sum(s > floor)), max(1, len(s) - 1), bound)
    gaps = [np.log10(s[i] / max(s[i + 1] if i + 1 < len(s) else 0.0, floor)) for i in range(limit)]
    return int(np.argmax(gaps)) + 1


def fmt(values):
    return " ".join("%.17g" % v for v in values)


def run(case, write=True):
    name, path, ucols, ycols, p, alpha, beta, n, n_markov = case
    data = np.loadtxt(os.path.join(ROOT, path))
    data = data - data.mean(axis=0)
    u, y = data[:, ucols], data[:, ycols]
    m = u.shape[1]
    d, ybar, rms = observer_markov(u, y, p)
    markov, gain = system_markov(d, ybar, m, alpha + beta)
    a, b, c, gm, s = era(markov, gain, m, alpha, beta, n)
    k = -gm  # vibiso's K: xhat+ = A xhat + B u + K (y - C xhat - D u)
    eig = np.linalg.eigvals(a)
    eig = eig[np.lexsort((eig.imag, -np.abs(eig)))]
    gaps = [abs(eig[i] - eig[j]) for i in range(len(eig)) for j in range(i + 1, len(eig))]
    auto = automatic_order(s, 2 * n)
    deadbeat = np.max(np.abs(np.linalg.eigvals(a - k @ c)))
    lines = [
        "# %s: written by tests/ident/reference/okid_reference.py (numpy %s); do not edit"
        % (name, np.__version__),
        "# data %s, means removed; inputs %s outputs %s (0-based columns)" % (path, ucols, ycols),
        "observer_order %d" % p,
        "hankel_rows %d" % alpha,
        "hankel_cols %d" % beta,
        "order %d" % n,
        "sv_floor %.17g" % SV_FLOOR,
        "automatic_order_bound %d" % (2 * n),
        "automatic_order %d" % auto,
        "residual_rms " + fmt(rms),
        "singular_values " + fmt(s),
        "eigenvalues " + fmt(np.column_stack([eig.real, eig.imag]).ravel()),
        "min_eigenvalue_gap %.17g" % min(gaps),
        "observer_spectral_radius %.17g" % deadbeat,
        "markov_count %d" % n_markov,
        "markov " + fmt(np.concatenate([markov[i].ravel() for i in range(n_markov)])),
    ]
    if write:
        out = os.path.join(HERE, "okid_%s.txt" % name)
        with open(out, "w") as f:
            f.write("\n".join(lines) + "\n")
        print("wrote", os.path.relpath(out, ROOT))
    return {"A": a, "B": b, "C": c, "D": d, "K": k, "s": s, "eig": eig, "auto": auto,
            "markov": markov, "rms": rms, "deadbeat": deadbeat}


def load_moen4(name):
    """A, B, C, D written by okid_octave.m (rows: sizes, then A, B, C, D row-major)."""
    with open(os.path.join(HERE, "okid_moen4_%s.txt" % name)) as f:
        lines = [line for line in f.read().split("\n") if line and not line.startswith("#")]
    n, m, q = (int(v) for v in lines[0].split())
    mats = [np.array(lines[i].split(), float) for i in range(1, 5)]
    return (mats[0].reshape(n, n), mats[1].reshape(n, m), mats[2].reshape(q, n),
            mats[3].reshape(q, m))


def simulate(a, b, c, d, u):
    x = np.zeros(a.shape[0])
    y = np.zeros((u.shape[0], c.shape[0]))
    for k in range(u.shape[0]):
        y[k] = c @ x + d @ u[k]
        x = a @ x + b @ u[k]
    return y


def modal_weights(a, b, c):
    """Eigenvalues of A and each mode's |C v_i| |w_i^T B| / |1 - lambda_i| (Frobenius)."""
    lam, v = np.linalg.eig(a)
    w = np.linalg.inv(v)
    weight = np.array([np.linalg.norm(np.outer(c @ v[:, i], w[i] @ b)) / abs(1.0 - lam[i])
                       for i in range(len(lam))])
    return lam, weight


def frequency(lam):
    return abs(np.angle(lam)) / (2.0 * np.pi)


def compare_octave():
    """OKID/ERA (this script) against moen4 at the same order, on the same mean-removed data."""
    for case in CASES:
        name, path, ucols, ycols = case[:4]
        r = run(case, write=False)
        a, b, c, d = load_moen4(name)
        data = np.loadtxt(os.path.join(ROOT, path))
        data = data - data.mean(axis=0)
        u, y = data[:, ucols], data[:, ycols]

        def fit(yh):
            return 100.0 * (1.0 - np.linalg.norm(y - yh, axis=0) /
                            np.linalg.norm(y, axis=0))

        ys_okid = simulate(r["A"], r["B"], r["C"], r["D"], u)
        ys_moen4 = simulate(a, b, c, d, u)
        print("%s (order %d, observer order %d):" % (name, case[7], case[4]))
        print("  simulation fit %% (100 (1 - |y - ysim| / |y|)): OKID/ERA %s, moen4 %s"
              % (np.round(fit(ys_okid), 1), np.round(fit(ys_moen4), 1)))
        print("  |ysim_okid - ysim_moen4| / |y| per output: %s"
              % np.round(np.linalg.norm(ys_okid - ys_moen4, axis=0) / np.linalg.norm(y, axis=0), 3))
        print("  modes of each model ranked by weight w = |residue| / |1 - lambda| (share of the DC")
        print("  gain); |lambda| and f = |angle| / 2 pi in cycles per sample:")
        e_okid, w_okid = modal_weights(r["A"], r["B"], r["C"])
        e_moen4, w_moen4 = modal_weights(a, b, c)
        for i, j in zip(np.argsort(-w_moen4), np.argsort(-w_okid)):
            print("    moen4 %8.4f%+.4fi |%.4f| f %.4f w %6.3f    OKID %8.4f%+.4fi |%.4f| f %.4f "
                  "w %6.3f" % (e_moen4[i].real, e_moen4[i].imag, abs(e_moen4[i]),
                               frequency(e_moen4[i]), w_moen4[i], e_okid[j].real, e_okid[j].imag,
                               abs(e_okid[j]), frequency(e_okid[j]), w_okid[j]))
        # Frequency response, each channel, relative RMS difference over 200 frequencies in the
        # whole band and below 0.05 cycles/sample, where the CD-player arm's inputs have 97 % of
        # their power (above it the data say almost nothing about G; the dryer's binary input
        # is broadband, 39 % below 0.05).
        def response(a_, b_, c_, d_, w):
            eye = np.eye(a_.shape[0])
            return np.array([c_ @ np.linalg.solve(np.exp(1j * wi) * eye - a_, b_) + d_
                             for wi in w])
        for label, top in (("0 .. 0.5", np.pi), ("0 .. 0.05", 0.1 * np.pi)):
            w = np.linspace(0.002, top, 200)
            g_okid = response(r["A"], r["B"], r["C"], r["D"], w)
            g_moen4 = response(a, b, c, d, w)
            diff = np.linalg.norm(g_okid - g_moen4, axis=0) / np.linalg.norm(g_moen4, axis=0)
            print("  frequency response |G_okid - G_moen4| / |G_moen4| per channel (row y_i, "
                  "column u_j), f in %s cycles/sample:" % label)
            print("    " + str(np.round(diff, 3)).replace("\n", "\n    "))
        power = np.abs(np.fft.rfft(u, axis=0)) ** 2
        f = np.fft.rfftfreq(u.shape[0])
        print("  input power below 0.05 cycles/sample: %s %%"
              % np.round(100 * power[f < 0.05].sum(axis=0) / power.sum(axis=0), 1))
        print("  D: OKID %s, moen4 %s" % (np.round(r["D"].ravel(), 4), np.round(d.ravel(), 4)))
        print("  OKID/ERA simulation fit % against the observer order p (same n, alpha, beta):")
        for p in (case[7] // len(ycols), 5, 8, 10, 15):
            if p * len(ycols) < case[7]:
                continue
            other = list(case)
            other[4] = p
            rp = run(tuple(other), write=False)
            print("    p = %2d: %s   max |eig(A - K C)| = %.3f"
                  % (p, np.round(fit(simulate(rp["A"], rp["B"], rp["C"], rp["D"], u)), 1),
                     rp["deadbeat"]))


if __name__ == "__main__":
    import sys
    if "--compare-octave" in sys.argv[1:]:
        compare_octave()
    else:
        for case in CASES:
            run(case)
