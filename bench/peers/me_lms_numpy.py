#!/usr/bin/env python3
"""Peer baseline: the multiple-error LMS replay of `vibiso replay` written the way a numpy user
would write it (one Python iteration per sample, numpy for the vector work), for timing beside
vibiso on the same machine and as an independent check of its result.

  /usr/bin/python3 me_lms_numpy.py LOG.h5 FF.h5

LOG.h5 is a simulated vibiso log (true plant in /truth/plant, disturbance and sensor noise in
/truth), FF.h5 a `vibiso synthesize --method melms` file (plant FIR, taps, mu; no error band,
no leakage, not normalized). Runs eq. (6) against the true plant with saturation at +-10 and
prints the samples per second and the overall attenuation over the second half of the record.
"""
import sys
import time

import h5py
import numpy as np


def main(log_path, ff_path):
    with h5py.File(log_path, "r") as f:
        a, b = f["truth/plant/A"][()], f["truth/plant/B"][()]
        c, d = f["truth/plant/C"][()], f["truth/plant/D"][()]
        y0 = f["truth/disturbance"][()] + f["truth/sensor_noise"][()]
        x = f["x"][()]
    with h5py.File(ff_path, "r") as f:
        g = f["melms"]
        taps = int(g.attrs["taps"])
        mu = float(g.attrs["mu"])
        assert g.attrs["normalized"] == 0 and g.attrs["leakage"] == 0
        assert g.attrs["error_band_high_hz"] == 0
        fir = g["plant_fir/taps"][()]  # (J, q m), row j = G_j output-major
    n, q = y0.shape
    m = b.shape[1]
    J = fir.shape[0]
    I = taps
    G = fir.reshape(J, q, m)  # G[j, l, mm]
    xs = x[:, 0]
    w = np.zeros((m, I))
    xh = np.zeros(max(I, J))  # newest first
    rh = np.zeros((I, q, m))  # filtered references r_lm(k - i), newest first
    s = np.zeros(a.shape[0])
    y = np.empty_like(y0)
    t0 = time.perf_counter()
    for k in range(n):
        xh = np.roll(xh, 1)
        xh[0] = xs[k]
        r = np.tensordot(xh[:J], G, axes=(0, 0))  # (q, m)
        rh = np.roll(rh, 1, axis=0)
        rh[0] = r
        u = np.clip(w @ xh[:I], -10.0, 10.0)
        yk = c @ s + d @ u + y0[k]
        s = a @ s + b @ u
        y[k] = yk
        # w_mi -= 2 mu sum_l eps_l r_lm(k - i)
        w -= 2.0 * mu * np.einsum("l,ilm->mi", yk, rh)
    elapsed = time.perf_counter() - t0
    half = n // 2
    att = 10 * np.log10((y0[half:] ** 2).sum() / (y[half:] ** 2).sum())
    print(f"samples {n}  loop {elapsed:.2f} s  {n / elapsed:.0f} samples/s  "
          f"attenuation {att:.2f} dB over the second half")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
