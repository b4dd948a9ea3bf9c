#!/usr/bin/python3
"""bench/peers/care_conditioning.py N [M]: how hard the peers' random CARE is at size N.

The system of ../shared/peers/care_scipy.py (rng = np.random.default_rng(1);
A = randn(n, n) / sqrt(n), B = randn(n, m), Q = I, R = I). Prints, for docs/algorithms.md
("Where double precision ends"):
  - ||X||_F, the extreme eigenvalues of X and ||A - B K||_F for scipy's solution;
  - a plain Kleinman iteration (scipy's Lyapunov solver) started from scipy's X: the relative
    residual ||res||_F / ||X||_F per step and the largest real part of the computed closed-loop
    eigenvalues;
  - a structure-preserving doubling iteration (Chu, Fan & Lin 2005, Cayley shift gamma = 1):
    the relative residual it ends with;
  - the residual floor of double precision: how much a half-ulp perturbation of X (what rounding
    the exact solution to doubles does) changes the residual, evaluated in long double.
  /usr/bin/python3 bench/peers/care_conditioning.py 200
"""
import sys

import numpy as np
import scipy.linalg as sl

n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
m = int(sys.argv[2]) if len(sys.argv) > 2 else 6
rng = np.random.default_rng(1)
A = rng.standard_normal((n, n)) / np.sqrt(n)
B = rng.standard_normal((n, m))
Q, G, I = np.eye(n), B @ B.T, np.eye(n)


def rel(X):
    return np.linalg.norm(A.T @ X + X @ A - X @ G @ X + Q) / np.linalg.norm(X)


X = sl.solve_continuous_are(A, B, Q, np.eye(m))
w = np.linalg.eigvalsh((X + X.T) / 2)
K = B.T @ X
print(f"n={n} m={m}: scipy X: relative residual {rel(X):.2e}, ||X||_F {np.linalg.norm(X):.2e}, "
      f"eig(X) in [{w[0]:.2e}, {w[-1]:.2e}], ||A - BK||_F {np.linalg.norm(A - B @ K):.2e}, "
      f"max Re eig(A - BK) {np.real(np.linalg.eigvals(A - B @ K)).max():+.3e}")

Xk = X.copy()
for step in range(8):
    Kk = B.T @ Xk
    Xk = sl.solve_continuous_lyapunov((A - B @ Kk).T, -(Q + Kk.T @ Kk))
    Xk = (Xk + Xk.T) / 2
    re = np.real(np.linalg.eigvals(A - G @ Xk)).max()
    print(f"Kleinman step {step + 1}: relative residual {rel(Xk):.2e}, "
          f"computed max Re eig(A - BK) {re:+.3e}")

gamma = 1.0
Ag = A - gamma * I
Agi = np.linalg.inv(Ag)
Wgi = np.linalg.inv(Ag + G @ Agi.T @ Q)
Ak, Gk, Hk = I + 2 * gamma * Wgi, 2 * gamma * Agi @ G @ Wgi.T, 2 * gamma * Wgi.T @ Q @ Agi
for k in range(60):
    W = I + Gk @ Hk
    WA, WG = np.linalg.solve(W, Ak), np.linalg.solve(W, Gk)
    Hn = Hk + Ak.T @ Hk @ WA
    Gk, Ak = Gk + Ak @ WG @ Ak.T, Ak @ WA
    done = np.linalg.norm(Hn - Hk) <= 1e-15 * np.linalg.norm(Hn)
    Hk = (Hn + Hn.T) / 2
    if done:
        break
print(f"doubling (gamma = {gamma}): {k + 1} iterations, relative residual {rel(Hk):.2e}")


def residual_ld(X):
    """The residual evaluated in long double (64-bit significand), to keep its own rounding out."""
    Al, Bl, Xl = A.astype(np.longdouble), B.astype(np.longdouble), X.astype(np.longdouble)
    Kl = Bl.T @ Xl
    return Al.T @ Xl + Xl @ Al - Kl.T @ Kl + np.eye(n, dtype=np.longdouble)


eps = np.finfo(float).eps
R0 = residual_ld(X)
for trial in range(3):
    E = eps * np.abs(X) * rng.uniform(-0.5, 0.5, X.shape)
    E = (E + E.T) / 2
    dR = (residual_ld(X + E) - R0).astype(np.float64)
    print(f"half-ulp perturbation {trial + 1} of X changes the relative residual by "
          f"{np.linalg.norm(dR) / np.linalg.norm(X):.2e}")
