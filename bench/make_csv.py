#!/usr/bin/python3
"""Writes the ingest benchmark's CSV: a synthetic vibration-isolation recording.

13 columns with a header: u1..u6 actuator commands (V, '%.6f'), y1..y6 accelerometers
(m/s^2, '%.9g', so small values print in exponent form), x1 a shaker-drive reference ('%.5f').
Rows are samples at 5 kHz. The content is deterministic for a given size (seeded generator).

    /usr/bin/python3 bench/make_csv.py --mb 200 -o /tmp/vibiso-bench/ingest_200MB.csv
    /usr/bin/python3 bench/make_csv.py --rows 1000 -o small.csv

Prints the number of rows and bytes written.
"""
import argparse
import os
import sys

import numpy as np

FS = 5000.0
BYTES_PER_ROW = 151  # measured average of the format below, to size --mb files


def block(rng, k0, n):
    t = (k0 + np.arange(n)) / FS
    cols = []
    for i in range(6):  # coloured excitation: two tones plus noise, volts
        f1, f2 = 7.0 + 3.1 * i, 61.0 + 17.0 * i
        cols.append(0.8 * np.sin(2 * np.pi * f1 * t) + 0.3 * np.sin(2 * np.pi * f2 * t + i)
                    + 0.05 * rng.standard_normal(n))
    for j in range(6):  # accelerations: a 50 Hz disturbance with harmonics, spread magnitudes
        scale = 10.0 ** (-1 - j % 4)
        cols.append(scale * (np.sin(2 * np.pi * 50.0 * t + 0.4 * j)
                             + 0.3 * np.sin(2 * np.pi * 150.0 * t)
                             + 0.02 * rng.standard_normal(n)))
    cols.append(np.sin(2 * np.pi * 50.0 * t))
    return np.column_stack(cols)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    size = ap.add_mutually_exclusive_group(required=True)
    size.add_argument("--mb", type=float, help="approximate file size in MB (1e6 bytes)")
    size.add_argument("--rows", type=int, help="number of data rows")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--seed", type=int, default=20240611)
    a = ap.parse_args()
    rows = a.rows if a.rows is not None else int(a.mb * 1e6 / BYTES_PER_ROW)
    rng = np.random.default_rng(a.seed)
    fmt = ",".join(["%.6f"] * 6 + ["%.9g"] * 6 + ["%.5f"])
    header = ",".join([f"u{i}" for i in range(1, 7)] + [f"y{i}" for i in range(1, 7)] + ["x1"])
    os.makedirs(os.path.dirname(os.path.abspath(a.output)), exist_ok=True)
    tmp = a.output + ".part"
    with open(tmp, "w") as f:
        f.write(header + "\n")
        step = 50000
        for k0 in range(0, rows, step):
            n = min(step, rows - k0)
            np.savetxt(f, block(rng, k0, n), fmt=fmt, delimiter=",")
    os.replace(tmp, a.output)
    print(f"{a.output}: {rows} rows, {os.path.getsize(a.output)} bytes", file=sys.stderr)


if __name__ == "__main__":
    main()
