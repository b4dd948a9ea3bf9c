#!/usr/bin/python3
"""Peer of `vibiso ingest` for the benchmark: the same job done the plain way.

numpy.loadtxt reads the whole CSV into memory, hashlib takes its SHA-256, and h5py writes the
same datasets and attributes a vibiso log has (docs/hdf5-schema.md): /u, /y, /x float64
(samples x channels, chunked 8192 rows, extensible) with channel_names / units /
sample_rate_hz / description, the root schema attributes, and /provenance.

    /usr/bin/python3 bench/peers/ingest_numpy.py bench.csv -o peer.h5 --fs 5000 \
        --inputs u1,u2,u3,u4,u5,u6 --outputs y1,y2,y3,y4,y5,y6 --reference x1
"""
import argparse
import datetime
import hashlib
import os
import sys

import h5py
import numpy as np


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def write_series(f, name, data, names, fs, description):
    d = f.create_dataset(name, data=data, chunks=(min(8192, max(1, len(data))), data.shape[1])
                         if data.shape[1] else None, maxshape=(None, data.shape[1]))
    s = h5py.string_dtype()
    d.attrs.create("channel_names", names, dtype=s)
    d.attrs.create("units", [""] * len(names), dtype=s)
    d.attrs["sample_rate_hz"] = fs
    d.attrs.create("description", description, dtype=s)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("input")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--fs", type=float, required=True)
    ap.add_argument("--inputs", required=True)
    ap.add_argument("--outputs", required=True)
    ap.add_argument("--reference", default="")
    a = ap.parse_args()

    with open(a.input) as f:
        header = f.readline().strip().split(",")
    table = np.loadtxt(a.input, delimiter=",", skiprows=1, dtype=np.float64, ndmin=2)
    if not np.isfinite(table).all():
        sys.exit(f"{a.input}: non-finite value")
    pick = lambda spec: [header.index(n) for n in spec.split(",") if n and n != "none"]
    iu, iy, ix = pick(a.inputs), pick(a.outputs), pick(a.reference)
    digest = sha256(a.input)

    tmp = a.output + ".tmp"
    s = h5py.string_dtype()
    with h5py.File(tmp, "w") as f:
        f.attrs.create("schema", "vibiso.log", dtype=s)
        f.attrs["schema_version"] = np.int64(1)
        f.attrs.create("vibiso_version", "peer-numpy", dtype=s)
        f.attrs.create("created_utc",
                       datetime.datetime.utcnow().strftime("%Y-%m-%dT%H:%M:%SZ"), dtype=s)
        f.attrs.create("command_line", " ".join(sys.argv), dtype=s)
        f.attrs.create("options", "[ingest]\n", dtype=s)
        f.attrs["sample_rate_hz"] = a.fs
        f.attrs["n_samples"] = np.int64(len(table))
        g = f.create_group("provenance")
        g.create_dataset("input_paths", data=[a.input], dtype=s)
        g.create_dataset("input_sha256", data=[digest], dtype=s)
        write_series(f, "u", np.ascontiguousarray(table[:, iu]), [header[i] for i in iu], a.fs,
                     "actuator commands")
        write_series(f, "y", np.ascontiguousarray(table[:, iy]), [header[i] for i in iy], a.fs,
                     "sensor outputs")
        if ix:
            write_series(f, "x", np.ascontiguousarray(table[:, ix]), [header[i] for i in ix],
                         a.fs, "disturbance-correlated reference")
    os.replace(tmp, a.output)


if __name__ == "__main__":
    main()
