#!/usr/bin/python3
"""The measured records of ../shared/data through every identify method, validated out of sample.

Each DaISy record is ingested as users have it (raw, offsets included, fs = 1: sample indices),
and every method is run with its defaults and --order auto, estimating on the first 2/3 and
validating on the last 1/3. Prints a markdown table (docs/algorithms.md, "Identification on
measured records") of the free-run fit on the validation part per output.

Usage: /usr/bin/python3 scripts/measured_identification.py VIBISO_BINARY
"""
import json
import os
import subprocess
import sys
import tempfile

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
data = os.path.join(root, "..", "shared", "data", "external")
RECORDS = [  # name, file, inputs, outputs
    ("dryer", "daisy-dryer/dryer.dat", "1", "2"),
    ("CD-player arm", "daisy-cd-player-arm/CD_player_arm.dat", "1,2", "3,4"),
    ("robot arm", "daisy-mechanical-siso/robot_arm.dat", "1", "2"),
    ("flutter", "daisy-mechanical-siso/flutter.dat", "1", "2"),
]


def run(vibiso, args):
    p = subprocess.run([vibiso, "--json"] + args, capture_output=True, text=True)
    try:
        j = json.loads(p.stdout) if p.stdout.strip() else {}
    except json.JSONDecodeError:
        j = {}
    return p.returncode, j, p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""


def main():
    vibiso = os.path.abspath(sys.argv[1])
    help_text = subprocess.run([vibiso, "identify", "--help"], capture_output=True, text=True).stdout
    methods = [("clearbox", ["--order", "auto"]), ("okid", ["--order", "auto"]), ("frf", [])]
    if "n4sid" in help_text:
        methods += [("n4sid", []), ("n4sid", ["--order", "auto"])]
    print("| record | method | options | order | free-run fit % (validation, per output) | exit / note |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, path, ins, outs in RECORDS:
            log = os.path.join(tmp, "log.h5")
            code, j, err = run(vibiso, ["ingest", os.path.join(data, path), "--fs", "1", "--inputs",
                                        ins, "--outputs", outs, "-o", log])
            if code != 0:
                print(f"| {name} | ingest failed | | | | {err} |")
                continue
            n = j["n_samples"]
            split = ["--estimate", f"0:{2 * n // 3}", "--validate-on", f"{2 * n // 3}:"]
            for method, extra in methods:
                model = os.path.join(tmp, "model.h5")
                code, r, err = run(vibiso, ["identify", log, "--method", method] + extra + split +
                                   ["-o", model])
                opts = " ".join(extra) or "defaults"
                if code != 0:
                    print(f"| {name} | {method} | {opts} | | | exit {code}: {err[:120]} |")
                    continue
                sel = r.get("order_selection")
                block = r.get(method, {})
                order = sel["chosen"] if sel else block.get("order", "")
                fits = [o["free_run_fit_pct"] for o in r["validation"]["outputs"]]
                fit_text = ", ".join("diverged" if f is None else f"{f:.1f}" for f in fits)
                flag = "unstable" if r.get("unstable") else ""
                print(f"| {name} | {method} | {opts} | {order} | {fit_text} | {flag} |")


if __name__ == "__main__":
    main()
