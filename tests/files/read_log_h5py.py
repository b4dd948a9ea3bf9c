#!/usr/bin/python3
"""Reads a log written by tests/files/write_sample_log.cc with h5py alone (no vibiso code) and
asserts the documented contract of docs/hdf5-schema.md: shapes, attribute types (str, str
arrays, int, float) and exact values.

    /usr/bin/python3 tests/files/read_log_h5py.py LOG.h5 [--output-only]

Exits 0 when every check holds, 1 with one line per failed check otherwise.
"""
import sys

import h5py
import numpy as np

FS = 500.0
N = 1237

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)


def is_str_array(a, n):
    return (isinstance(a, np.ndarray) and a.shape == (n,)
            and all(isinstance(s, str) for s in a.tolist()))


def main():
    path = sys.argv[1]
    output_only = "--output-only" in sys.argv[2:]
    m = 0 if output_only else 2
    k = np.arange(N)
    with h5py.File(path, "r") as f:
        a = f.attrs
        check(a["schema"] == "vibiso.log" and isinstance(a["schema"], str), "schema is str 'vibiso.log'")
        check(isinstance(a["schema_version"], np.integer) and a["schema_version"] == 1,
              "schema_version is integer 1")
        check(isinstance(a["n_samples"], np.int64) and a["n_samples"] == N, "n_samples is int64 N")
        check(isinstance(a["sample_rate_hz"], np.float64) and a["sample_rate_hz"] == FS,
              "sample_rate_hz is float64")
        for key in ("vibiso_version", "created_utc", "command_line", "options"):
            check(isinstance(a[key], str), f"root attribute {key} is str")
        check(a["created_utc"].endswith("Z") and "T" in a["created_utc"], "created_utc ISO 8601 UTC")
        check(a["options"] == "answer = 42\n", "options TOML text")

        y = f["y"]
        check(y.shape == (N, 3) and y.dtype == np.float64, f"/y shape (N, 3) float64, got {y.shape}")
        check(is_str_array(y.attrs["channel_names"], 3), "/y channel_names is a str array of 3")
        check(list(y.attrs["channel_names"]) == ["acc_1", "acc_2", "acc_3"], "/y names")
        check(list(y.attrs["units"]) == ["m/s^2"] * 3, "/y units")
        check(y.attrs["sample_rate_hz"] == FS, "/y sample_rate_hz")
        check(y.attrs["description"] == "sensor outputs", "/y description")
        want_y = np.stack([0.5 * (i + 1) * np.cos(2 * np.pi * 11 * k / FS) + k * 1e-3
                           for i in range(3)], axis=1)
        # Same formula, same IEEE operations in C++ and numpy except cos/sin implementations,
        # which agree to the last ulp or two.
        check(y.shape == want_y.shape and np.max(np.abs(y[()] - want_y)) < 1e-12, "/y values")
        check(y.chunks is not None and y.chunks[0] == 256, f"/y chunked along time, got {y.chunks}")
        check(y.maxshape == (None, 3), f"/y extensible along time, got {y.maxshape}")
        # Damaged files (docs/hdf5-schema.md): checksummed data, NaN fill, the 1.8 format.
        check(y.fletcher32, "/y carries the Fletcher-32 checksum")
        check(np.isnan(y.fillvalue), f"/y fill value NaN, got {y.fillvalue}")
        check(f.id.get_create_plist().get_version()[0] >= 2,
              f"superblock version 2 or later, got {f.id.get_create_plist().get_version()}")

        u = f["u"]
        check(u.shape == (N, m), f"/u shape (N, {m}), got {u.shape}")
        check(u[()].shape == (N, m), "/u reads as an (N, m) array")
        check(is_str_array(u.attrs["channel_names"], m), f"/u channel_names is a str array of {m}")
        if not output_only:
            want_u = np.stack([np.sin(2 * np.pi * 7 * (j + 1) * k / FS) for j in range(m)], axis=1)
            check(u.shape == want_u.shape and np.max(np.abs(u[()] - want_u)) < 1e-12, "/u values")
            x = f["x"]
            check(x.shape == (N, 1), "/x shape")
            check(x.shape == (N, 1) and np.array_equal(x[:, 0], (k % 50) / 50.0), "/x values exact")
            check(x.attrs["description"] == "disturbance-correlated reference", "/x description")
        else:
            check("x" not in f, "no /x in an output-only sample")

        p = f["provenance"]
        paths = p["input_paths"].asstr()[()]
        sums = p["input_sha256"].asstr()[()]
        check(list(paths) == ["inputs/run1.csv"], "provenance input_paths")
        check(list(sums) == ["a" * 64], "provenance input_sha256")

        t = f["truth"]
        check(isinstance(t.attrs["scenario"], str) and "sample" in t.attrs["scenario"], "truth scenario")
        check(np.array_equal(t["disturbance"][()], y[()]), "truth disturbance equals y")
        if not output_only:
            pl = t["plant"]
            A = pl["A"][()]
            check(A.shape == (2, 2) and A[0, 1] == 0.1 and A[1, 0] == -0.1, "plant A row-major, A[i,j] = A(i,j)")
            check(pl["C"].shape == (3, 2) and pl["D"][2, 1] == 0.25, "plant C shape, D(2,1)")
            check(pl.attrs["dt"] == 1.0 / FS, "plant dt")
            check(list(pl.attrs["state_names"]) == ["q1", "q2"], "plant state_names")
            check(list(pl.attrs["input_names"]) == ["drive_x", "drive_y"], "plant input_names")
    return report()


def report():
    for fl in failures:
        print(f"read_log_h5py: FAIL: {fl}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Exception as e:  # a missing dataset or attribute is a failed check, not a crash
        failures.append(f"{type(e).__name__}: {e}")
        sys.exit(report())
