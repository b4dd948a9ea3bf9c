#!/usr/bin/env python3
"""Reference 99 % points of chi-squared for tests/ident/validation_test.cc.

Independent of the library's Wilson-Hilferty approximation: the regularised lower incomplete
gamma function P(d/2, x/2) by its power series, inverted by bisection (standard library only;
scipy.stats.chi2.ppf(0.99, d) gives the same digits).

    python3 tests/ident/reference/validation_chi2_quantiles.py
"""
import math


def lower_gamma_regularised(s, x):
    term = 1.0 / s
    total = term
    n = 1
    while term > 1e-17 * total:
        term *= x / (s + n)
        total += term
        n += 1
    return total * math.exp(-x + s * math.log(x) - math.lgamma(s))


def chi2_ppf(p, d):
    lo, hi = 0.0, 10.0 * d + 100.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if lower_gamma_regularised(0.5 * d, 0.5 * mid) < p:
            lo = mid
        else:
            hi = mid
    return lo


if __name__ == "__main__":
    for d in (5, 25):
        print(f"chi2.ppf(0.99, {d}) = {chi2_ppf(0.99, d):.4f}")
