#!/usr/bin/env python3
"""Compares two folders written by scripts/json_snapshot.sh, summary by summary.

    python3 scripts/json_compare.py BEFORE_DIR AFTER_DIR [--rtol 1e-12]

Numbers agree when |a - b| <= rtol * max(|a|, |b|) (or both are null); strings, keys and list
lengths must be equal, except the keys listed in IGNORED (paths of scratch folders, clocks).
Prints one line per difference and a closing count; exits 1 when any summary differs.
"""
import argparse
import json
import math
import pathlib
import sys

# Clocks (and the throughput they give), and the SHA-256 of input files (their bytes hold their creation time).
IGNORED = {"elapsed_s", "seconds", "mb_per_s", "created_utc", "sha256"}


def diff(a, b, path, rtol, out):
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        if a != b:
            out.append(f"{path}: {a!r} != {b!r}")
        return
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if math.isnan(a) and math.isnan(b):
            return
        if abs(a - b) > rtol * max(abs(a), abs(b)):
            out.append(f"{path}: {a!r} != {b!r}")
        return
    if type(a) is not type(b):
        out.append(f"{path}: {type(a).__name__} != {type(b).__name__}")
        return
    if isinstance(a, dict):
        for k in sorted(set(a) | set(b)):
            if k in IGNORED:
                continue
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'after' if k in b else 'before'}")
            else:
                diff(a[k], b[k], f"{path}.{k}", rtol, out)
    elif isinstance(a, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} items != {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]", rtol, out)
    elif a != b:
        out.append(f"{path}: {a!r} != {b!r}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--rtol", type=float, default=1e-12)
    args = ap.parse_args()
    total = differing = 0
    for f in sorted(pathlib.Path(args.before).glob("*.jsonl")):
        g = pathlib.Path(args.after) / f.name
        a = f.read_text().splitlines()
        b = g.read_text().splitlines() if g.exists() else []
        if len(a) != len(b):
            print(f"{f.stem}: {len(a)} summaries before, {len(b)} after")
            differing += 1
        for i, (x, y) in enumerate(zip(a, b)):
            total += 1
            out = []
            diff(json.loads(x), json.loads(y), f"{f.stem}[{i}]", args.rtol, out)
            differing += bool(out)
            for line in out:
                print(line)
    print(f"{total - differing} identical, {differing} differing summaries")
    return 1 if differing else 0


if __name__ == "__main__":
    sys.exit(main())
