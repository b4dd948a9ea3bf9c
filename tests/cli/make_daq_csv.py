#!/usr/bin/env python3
"""Writes a simulated vibiso log out the way a DAQ would, with its truth stripped.

    python3 tests/cli/make_daq_csv.py LOG.h5 OUT.csv [--plain] [--seed N]

The result is what a user brings from a rig rather than what vibiso simulates:
  - ';'-separated with a comment preamble ('# ...' lines) and a time column 'time [s]';
  - headers 'name [unit]': sensors in mV ('geo1 [mV]', scaled by 1000 from the log's m/s or V),
    actuator drives 'piezo1 [V]', the reference 'shaker [V]';
  - each sensor with a DC offset of 2-8 mV and a slow linear drift (0.05 mV/s), against a
    signal of about 1 mV;
  - sensor 1 clipped at the 99.8th percentile of |y1| (a saturated DAQ range: runs of equal
    samples at the rail).
--plain writes the same numbers as a comma-separated table with plain header names and no time
column or preamble (sensors still in mV with their offsets, drift and clipping).
The truth (/truth) is not written: vibiso must treat the file as a recording.
Prints one line: rows, offsets (mV), clipped sample count.
"""
import argparse

import h5py
import numpy as np


def names(ds, prefix):
    n = ds.shape[1]
    raw = ds.attrs.get("channel_names", [])
    got = [s.decode() if isinstance(s, bytes) else str(s) for s in raw]
    return got if len(got) == n else [f"{prefix}{i + 1}" for i in range(n)]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("log")
    p.add_argument("out")
    p.add_argument("--plain", action="store_true")
    p.add_argument("--seed", type=int, default=7)
    a = p.parse_args()
    rng = np.random.default_rng(a.seed)
    with h5py.File(a.log, "r") as f:
        fs = float(f.attrs["sample_rate_hz"])
        u = f["u"][()]
        y = f["y"][()] * 1e3  # sensors in mV
        x = f["x"][()] if "x" in f else np.zeros((y.shape[0], 0))
    n, q = y.shape
    t = np.arange(n) / fs
    offsets = rng.uniform(2.0, 8.0, q)
    y = y + offsets + 0.05 * t[:, None]  # mV, mV/s
    rail = np.quantile(np.abs(y[:, 0] - offsets[0]), 0.998) + offsets[0]
    clipped = int(np.count_nonzero(y[:, 0] >= rail))
    y[:, 0] = np.minimum(y[:, 0], rail)
    cols = [f"geo{i + 1}" for i in range(q)]
    ucols = [f"piezo{i + 1}" for i in range(u.shape[1])]
    xcols = ["shaker" if x.shape[1] == 1 else f"shaker{i + 1}" for i in range(x.shape[1])]
    with open(a.out, "w") as out:
        if a.plain:
            out.write(",".join(ucols + cols + xcols) + "\n")
            data = np.hstack([u, y, x])
            np.savetxt(out, data, delimiter=",", fmt="%.9g")
        else:
            out.write("# exported by a DAQ: vibiso test rig, channel table below\n")
            out.write(f"# sample rate {fs:g} Hz; sensors in mV, drives in V\n")
            header = (["time [s]"] + [f"{c} [V]" for c in ucols] + [f"{c} [mV]" for c in cols] +
                      [f"{c} [V]" for c in xcols])
            out.write(";".join(header) + "\n")
            data = np.hstack([t[:, None], u, y, x])
            np.savetxt(out, data, delimiter=";", fmt="%.9g")
    print(f"{n} rows, offsets {', '.join(f'{o:.2f}' for o in offsets)} mV, {clipped} clipped")


if __name__ == "__main__":
    main()
