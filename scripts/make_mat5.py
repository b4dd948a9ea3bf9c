#!/usr/bin/env python3
"""Writes small MATLAB v5 MAT-files (uncompressed and zlib-compressed variables) into a folder:
seeds for the .mat fuzz harness (scripts/fuzz.sh), made without MATLAB or SciPy. The layout is
the MAT-File Format reference's: a 128-byte text header, then one miMATRIX element a variable
(array flags, dimensions, name, real part), each element padded to 8 bytes; a compressed
variable is one miCOMPRESSED element holding the zlib stream of its miMATRIX element.
Usage: make_mat5.py OUT_DIR"""
import math
import os
import struct
import sys
import zlib

MI_INT8, MI_INT16, MI_INT32, MI_UINT32, MI_DOUBLE, MI_MATRIX, MI_COMPRESSED = 1, 3, 5, 6, 9, 14, 15
MX_DOUBLE, MX_INT16 = 6, 10


def element(kind, payload):
    pad = (-len(payload)) % 8
    return struct.pack("<II", kind, len(payload)) + payload + b"\0" * pad


def matrix(name, rows, cols, values, mx=MX_DOUBLE):
    flags = element(MI_UINT32, struct.pack("<II", mx, 0))
    dims = element(MI_INT32, struct.pack("<ii", rows, cols))
    nm = element(MI_INT8, name.encode())
    if mx == MX_INT16:
        real = element(MI_INT16, struct.pack("<%dh" % len(values), *values))
    else:
        real = element(MI_DOUBLE, struct.pack("<%dd" % len(values), *values))
    return element(MI_MATRIX, flags + dims + nm + real)


def header():
    text = b"MATLAB 5.0 MAT-file, written by vibiso scripts/make_mat5.py"
    return text.ljust(116, b" ") + b"\0" * 8 + struct.pack("<H", 0x0100) + b"IM"


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    n = 64
    y = [math.sin(0.3 * k) for k in range(n)]
    cols = [math.sin(0.1 * k) for k in range(n)] + [math.cos(0.1 * k) for k in range(n)]
    files = {
        "column.mat": matrix("y", n, 1, y),
        "two_columns_and_fs.mat": matrix("data", n, 2, cols) + matrix("Fs", 1, 1, [1000.0]),
        "int16_row.mat": matrix("s", 1, 32, [int(1000 * v) for v in y[:32]], MX_INT16),
        "compressed.mat": element(MI_COMPRESSED, zlib.compress(matrix("y", n, 1, y)))
                          + element(MI_COMPRESSED, zlib.compress(matrix("fs", 1, 1, [50.0]))),
    }
    for name, body in files.items():
        with open(os.path.join(out, name), "wb") as f:
            f.write(header() + body)


if __name__ == "__main__":
    main()
