#!/usr/bin/env python3
"""The dependency rule of docs/architecture.md, checked on the sources.

    python3 tests/architecture/layering_test.py [PROJECT_ROOT]

Every #include "vibiso/<module>/..." in lib/vibiso/<module>/ must name a module at the same
storey or below (arrows point down only), and the algorithm modules (core ... replay) must not
include a file-format library (HDF5, toml++, matio, libsndfile, OpenSSL). Prints one line per
violation; exits 1 when there is any.
"""
import os
import re
import sys

# Storeys, lowest first. A module may include its own storey and those below.
STOREY = {
    "core": 0, "dsp": 1, "plant": 1, "scenario": 2, "ident": 2, "control": 3, "replay": 4,
    "files": 5, "report": 6, "stages": 7,
}
ALGORITHMS = {"core", "dsp", "plant", "scenario", "ident", "control", "replay"}
FILE_FORMAT_HEADERS = re.compile(r'#include\s*<(hdf5|H5[A-Za-z]*|toml\+\+|matio|sndfile|openssl)')
VIBISO_INCLUDE = re.compile(r'#include\s*"vibiso/([a-z_]+)/')


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    lib = os.path.join(root, "lib", "vibiso")
    violations = 0
    checked = 0
    for folder, _, files in os.walk(lib):
        for name in sorted(files):
            if not name.endswith((".h", ".cc")):
                continue
            path = os.path.join(folder, name)
            module = os.path.relpath(path, lib).split(os.sep)[0]
            if module not in STOREY:
                print(f"{path}: module '{module}' has no storey in this test (add it)")
                violations += 1
                continue
            checked += 1
            with open(path, encoding="utf-8") as f:
                for number, line in enumerate(f, 1):
                    m = VIBISO_INCLUDE.match(line)
                    if m and m.group(1) in STOREY and STOREY[m.group(1)] > STOREY[module]:
                        print(f"{path}:{number}: {module} includes {m.group(1)}, a storey above")
                        violations += 1
                    if module in ALGORITHMS and FILE_FORMAT_HEADERS.match(line):
                        print(f"{path}:{number}: algorithm module {module} includes a "
                              "file-format library")
                        violations += 1
    print(f"{checked} files checked, {violations} violations")
    return 1 if violations or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
