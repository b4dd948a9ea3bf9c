#!/usr/bin/python3
"""Reference optima for the partial-cancellation QP (Agrawal & Chen 2004, eqs. 35-40).

    minimise   J = beta^T D^T D beta
    subject to 0 <= beta <= 1,   C (1 - beta) <= u_max

solved exactly, independently of NLopt, by enumerating active sets: each beta_i is at 0, at 1
or free, and a subset of the command rows is binding (no more than there are free variables).
For each choice the equality-constrained QP is solved through its KKT linear system; a choice
whose solution is primal feasible and has non-negative multipliers is a KKT point, hence
(convex problem) a global minimiser. All KKT points found must agree in J and D beta; the
script stops with an error otherwise.

Regenerate (writes qp_reference.json beside this script; numpy only, seeded):
    /usr/bin/python3 tests/control/batch/reference/qp_reference.py
"""
import itertools
import json
import os
import sys

import numpy as np

FEAS_TOL = 1e-11   # primal feasibility of a candidate, relative (beta in [0, 1], C rows vs u)
DUAL_TOL = 1e-11   # multiplier sign, relative to the gradient scale
SYS_TOL = 1e-9     # residual of the (least-squares) KKT solve: the system must be consistent
AGREE_TOL = 1e-10  # all KKT points must give the same J and D beta (relative to J(1))


def solve_exact(D, C, u):
    q, f = D.shape
    H = D.T @ D
    ones = np.ones(f)
    j1 = float(ones @ H @ ones)
    gscale = max(np.linalg.norm(2 * H @ ones), 1e-300)
    found = []
    for status in itertools.product((0, 1, 2), repeat=f):  # 0: beta=0, 1: beta=1, 2: free
        F = [i for i in range(f) if status[i] == 2]
        fixed = np.array([0.0 if s == 0 else 1.0 if s == 1 else 0.0 for s in status])
        nf = len(F)
        for na in range(0, min(nf, C.shape[0]) + 1):
            for A in itertools.combinations(range(C.shape[0]), na):
                A = list(A)
                beta = fixed.copy()
                nu = np.zeros(len(A))
                if nf > 0:
                    DF = D[:, F]
                    r0 = D @ fixed
                    K = np.zeros((nf + na, nf + na))
                    rhs = np.zeros(nf + na)
                    K[:nf, :nf] = 2 * DF.T @ DF
                    rhs[:nf] = -2 * DF.T @ r0
                    # binding row k: C_k beta = C_k 1 - u_k
                    CA = C[np.ix_(A, F)]
                    K[nf:, :nf] = CA
                    K[:nf, nf:] = -CA.T  # stationarity 2H beta - C_A^T nu = 0 on F
                    if na:  # fixed[F] = 0, so C_A fixed is the fixed variables' share
                        rhs[nf:] = C[A] @ ones - u[A] - C[A] @ fixed
                    sol, *_ = np.linalg.lstsq(K, rhs, rcond=None)
                    if np.linalg.norm(K @ sol - rhs) > SYS_TOL * max(1.0, np.linalg.norm(rhs)):
                        continue
                    beta[F] = sol[:nf]
                    nu = sol[nf:]
                # primal feasibility
                if beta.min() < -FEAS_TOL or beta.max() > 1 + FEAS_TOL:
                    continue
                cmd = C @ (1 - beta)
                if np.any(cmd > u * (1 + FEAS_TOL)):
                    continue
                # dual feasibility
                if np.any(nu < -DUAL_TOL * gscale):
                    continue
                r = 2 * H @ beta - (C[A].T @ nu if na else 0.0)
                ok = True
                for i in range(f):
                    if status[i] == 0 and r[i] < -DUAL_TOL * gscale:  # -beta_i <= 0: lam = r_i
                        ok = False
                    if status[i] == 1 and r[i] > DUAL_TOL * gscale:  # beta_i <= 1: mu = -r_i
                        ok = False
                    if status[i] == 2 and abs(r[i]) > 1e-8 * gscale:
                        ok = False
                if not ok:
                    continue
                found.append(np.clip(beta, 0.0, 1.0))
    if not found:
        sys.exit("qp_reference.py: no KKT point found (tolerances?)")
    js = [float(b @ H @ b) for b in found]
    best = found[int(np.argmin(js))]
    for b, j in zip(found, js):
        if abs(j - min(js)) > AGREE_TOL * j1 or np.linalg.norm(D @ (b - best)) > np.sqrt(
                AGREE_TOL * j1):
            sys.exit("qp_reference.py: KKT points disagree: J %r vs %r" % (j, min(js)))
    return best, min(js), len(found)


def main():
    rng = np.random.default_rng(20040601)
    shapes = ([(5, 6, 6)] * 12 + [(3, 2, 4)] * 4 + [(4, 6, 3)] * 4 + [(6, 3, 4)] * 4 +
              [(2, 1, 1)] * 2 + [(6, 6, 2)] * 4)
    instances = []
    for n, (f, m, q) in enumerate(shapes):
        D = np.round(rng.uniform(0.0, 1.0, (q, f)), 4)
        C = np.round(rng.uniform(0.0, 1.0, (m, f)), 4)
        need = C.sum(axis=1)
        if n % 2 == 0:  # the paper's one limit for all actuators
            u = np.full(m, np.round(rng.uniform(0.2, 0.8) * need.max(), 4))
        else:
            u = np.round(need * rng.uniform(0.2, 0.9, m), 4)
        u = np.maximum(u, 1e-3)
        beta, j, count = solve_exact(D, C, u)
        instances.append({
            "D": D.tolist(),
            "C": C.tolist(),
            "u_max": u.tolist(),
            "objective": j,
            "beta": beta.tolist(),
            "D_beta": (D @ beta).tolist(),
            "kkt_points": count,
        })
    out = {
        "generator": "tests/control/batch/reference/qp_reference.py (exact active-set enumeration)",
        "regenerate": "/usr/bin/python3 tests/control/batch/reference/qp_reference.py",
        "numpy": np.__version__,
        "instances": instances,
    }
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "qp_reference.json")
    with open(path + ".tmp", "w") as fh:
        json.dump(out, fh, indent=None, separators=(",", ":"))
        fh.write("\n")
    os.replace(path + ".tmp", path)
    print("wrote %s: %d instances" % (path, len(instances)))


if __name__ == "__main__":
    main()
