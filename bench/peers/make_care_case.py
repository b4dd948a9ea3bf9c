#!/usr/bin/python3
"""bench/peers/make_care_case.py N M OUT: the random CARE system of ../shared/peers/care_scipy.py.

Builds exactly what care_scipy.py solves (rng = np.random.default_rng(1);
A = rng.standard_normal((n, n)) / sqrt(n); B = rng.standard_normal((n, m)); Q = I, R = I) and
writes A and B as text for bench/riccati_bench: a header line "n m", then the n rows of A, then
the n rows of B, whitespace-separated, 17 significant digits (exact round trip of a double).
"""
import os
import sys

import numpy as np

if len(sys.argv) != 4:
    sys.exit("usage: make_care_case.py N M OUT")
n, m, out = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
rng = np.random.default_rng(1)
A = rng.standard_normal((n, n)) / np.sqrt(n)
B = rng.standard_normal((n, m))
with open(out + ".tmp", "w") as f:
    f.write(f"{n} {m}\n")
    for M in (A, B):
        for row in M:
            f.write(" ".join(f"{v:.17g}" for v in row) + "\n")
os.replace(out + ".tmp", out)
