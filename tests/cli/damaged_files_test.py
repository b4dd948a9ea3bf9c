#!/usr/bin/python3
"""Damaged copies of every vibiso file kind through `vibiso info` and the stage that reads it.

    damaged_files_test.py VIBISO SRC [--copies N] [--seed S] [--keep DIR] [--kinds K,...]
                          [--[no-]regressions]

Writes one small file of each kind with vibiso itself (log, model, feedforward, replay), then
makes N damaged copies of each (default 2000, or $VIBISO_DAMAGED_COPIES) and runs each copy
through `vibiso info` and through the stage that reads that kind:

    log      -> vibiso identify        model  -> vibiso synthesize
    ff       -> vibiso replay          replay -> vibiso export signals

The damage is seeded (--seed, default 18), but the sound files differ from run to run (their
creation times), so --keep DIR is the way to keep a copy that broke the rules; four
kinds in turn: 1-20 random bytes anywhere (as the issue's first run did), 1-20 random bytes in
the first 8 KiB (where HDF5 keeps the superblock and most metadata), a run of 4-64 bytes set to
0x00, 0xff or noise, and truncation at a random length.

Every run must end by itself within 20 s, never by a signal, with exit 0 (the damage missed
everything the command reads) or exit 3 with exactly one line on stderr (naming the file when it
says the file is damaged), and no output left behind when it failed. --keep DIR saves each copy that broke the rule.

First, every file of tests/files/damaged/ (gzipped damaged files that once crashed vibiso, named
for the command that crashed and the defect) goes through that command and `info`: exit 3 (with
--regressions, the default when all four kinds run; the suite runs one test per kind, the log's
with the regressions: tests/cli/CMakeLists.txt).
"""
import argparse
import collections
import concurrent.futures
import gzip
import os
import random
import shutil
import subprocess
import sys
import tempfile

TIMEOUT_S = 20  # the limit for "did not finish"


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, timeout=TIMEOUT_S, **kw)


def make_files(vibiso, work):
    """One file of each kind, written by vibiso itself; returns {kind: path}."""
    f = {k: os.path.join(work, k + ".h5") for k in ("log", "model", "ff", "replay")}
    steps = [
        [vibiso, "simulate", "--scenario", "random-mimo-small", "--duration", "0.5",
         "--compression", "4", "-o", f["log"], "-q"],
        [vibiso, "identify", f["log"], "--order", "8", "-o", f["model"], "-q"],
        [vibiso, "synthesize", f["model"], "--method", "fdcb", "-o", f["ff"], "-q"],
        [vibiso, "replay", "--ff", f["ff"], "--log", f["log"], "-o", f["replay"], "-q"],
    ]
    for s in steps:
        r = run(s)
        if r.returncode != 0:
            sys.exit("cannot make the sound files: %s: %s" % (" ".join(s), r.stderr.decode()))
    return f


def stage_command(vibiso, kind, damaged, sound, out):
    if kind == "log":
        return [vibiso, "identify", damaged, "--order", "8", "-o", out, "-q"]
    if kind == "model":
        return [vibiso, "synthesize", damaged, "--method", "fdcb", "-o", out, "-q"]
    if kind == "ff":
        return [vibiso, "replay", "--ff", damaged, "--log", sound["log"], "-o", out, "-q"]
    return [vibiso, "export", "signals", damaged, "-o", out + ".csv", "-q"]


def damage(data, rng, i):
    b = bytearray(data)
    way = i % 4
    if way == 0:
        for _ in range(rng.randint(1, 20)):
            b[rng.randrange(len(b))] = rng.randrange(256)
    elif way == 1:
        for _ in range(rng.randint(1, 20)):
            b[rng.randrange(min(len(b), 8192))] = rng.randrange(256)
    elif way == 2:
        n = rng.randint(4, 64)
        at = rng.randrange(len(b) - n)
        fill = rng.choice([0x00, 0xFF, None])
        for k in range(at, at + n):
            b[k] = rng.randrange(256) if fill is None else fill
    else:
        del b[rng.randrange(len(b)):]
    return bytes(b)


def info_text(stdout, path):
    """vibiso info's text without the lines that name files of the scratch folder (the file
    itself, the command line that wrote it, its inputs) or the file's size."""
    work = os.path.dirname(path)
    return "\n".join(l for l in stdout.decode(errors="replace").split("\n")
                     if work not in l and "KiB" not in l)


def check(cmd, damaged, out_prefix, sound_info):
    """(None or the rule broken, outcome) for one run."""
    try:
        r = run(cmd, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        return "did not finish in %d s" % TIMEOUT_S, "timeout"
    left = [p for p in os.listdir(os.path.dirname(out_prefix))
            if p.startswith(os.path.basename(out_prefix))]
    if r.returncode < 0:
        return "killed by signal %d" % -r.returncode, "signal"
    lines = r.stderr.decode(errors="replace").strip("\n").split("\n") if r.stderr else []
    if r.returncode == 0:
        # Not a failure of the rules, but counted: damage that read back as other values.
        if sound_info is not None and info_text(r.stdout, damaged) != sound_info:
            return None, "exit 0, read differently"
        return None, "exit 0"
    if r.returncode != 3:
        return "exit %d: %s" % (r.returncode, " | ".join(lines)[:300]), "exit %d" % r.returncode
    if len(lines) != 1:
        return "%d stderr lines: %s" % (len(lines), " | ".join(lines)[:300]), "lines"
    if "damaged" in lines[0] and damaged not in lines[0]:
        return "the error does not name the file: " + lines[0][:300], "unnamed"
    if left:
        return "left %s behind after failing" % left, "output"
    return None, "exit 3"


def regressions(vibiso, src, work):
    """The damaged files that once crashed vibiso (tests/files/damaged/COMMAND-WHAT.h5.gz):
    each through the command its name starts with and through info; returns the failures."""
    folder = os.path.join(src, "tests", "files", "damaged")
    failures = []
    for name in sorted(os.listdir(folder)):
        if not name.endswith(".h5.gz"):
            continue
        path = os.path.join(work, name[:-3])
        with gzip.open(os.path.join(folder, name)) as z, open(path, "wb") as out:
            out.write(z.read())
        out = os.path.join(work, "regression-" + name)
        if name.startswith("export-signals-"):
            stage = [vibiso, "export", "signals", path, "-o", out + ".csv", "-q"]
        elif name.startswith("synthesize-"):
            stage = [vibiso, "synthesize", path, "--method", "fdcb", "-o", out, "-q"]
        elif name.startswith("info-"):
            stage = None
        else:
            failures.append("%s: no command for this name" % name)
            continue
        for cmd in ([vibiso, "info", path, "-q"], stage):
            if cmd is None:
                continue
            why, outcome = check(cmd, path, out, None)
            if why is not None or outcome != "exit 3":
                failures.append("%s through %s: %s" % (name, cmd[1], why or outcome))
    return failures


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vibiso")
    ap.add_argument("src")
    ap.add_argument("--copies", type=int,
                    default=int(os.environ.get("VIBISO_DAMAGED_COPIES", "2000")))
    ap.add_argument("--seed", type=int, default=18)
    ap.add_argument("--keep")
    ap.add_argument("--kinds", default="log,model,ff,replay",
                    help="comma-separated subset of log, model, ff, replay")
    ap.add_argument("--regressions", action=argparse.BooleanOptionalAction, default=None,
                    help="run tests/files/damaged/ first (default: when all kinds run)")
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="vibiso-damaged-")
    try:
        kinds = a.kinds.split(",")
        unknown = [k for k in kinds if k not in ("log", "model", "ff", "replay")]
        if unknown:
            sys.exit("--kinds: expected log, model, ff or replay, got %s" % ",".join(unknown))
        with_regressions = (a.regressions if a.regressions is not None else
                            len(set(kinds)) == 4)
        failures = regressions(a.vibiso, a.src, work) if with_regressions else []
        for f in failures:
            print("FAIL: regression " + f)
        sound = make_files(a.vibiso, work)
        sound_info = {}
        for kind, path in sound.items():
            r = run([a.vibiso, "info", path, "-q"])
            sound_info[kind] = info_text(r.stdout, path)
        jobs = []
        for kind, path in sound.items():
            if kind not in kinds:
                continue
            data = open(path, "rb").read()
            rng = random.Random("%d-%s" % (a.seed, kind))
            for i in range(a.copies):
                d = os.path.join(work, "%s-%05d.h5" % (kind, i))
                with open(d, "wb") as fh:
                    fh.write(damage(data, rng, i))
                for which in ("info", "stage"):
                    outdir = os.path.join(work, "out-%s-%05d-%s" % (kind, i, which))
                    os.mkdir(outdir)
                    out = os.path.join(outdir, "result.h5")
                    cmd = ([a.vibiso, "info", d, "-q"] if which == "info" else
                           stage_command(a.vibiso, kind, d, sound, out))
                    jobs.append((kind, i, which, cmd, d, out))
        tally = collections.Counter()
        broken = []
        workers = max(1, os.cpu_count() or 1)
        with concurrent.futures.ThreadPoolExecutor(workers) as pool:
            futures = {pool.submit(check, j[3], j[4], j[5],
                                   sound_info[j[0]] if j[2] == "info" else None): j
                       for j in jobs}
            for fut in concurrent.futures.as_completed(futures):
                kind, i, which, cmd, d, _ = futures[fut]
                why, outcome = fut.result()
                tally[(kind, which, outcome)] += 1
                if why is not None:
                    broken.append((kind, i, which, why, cmd))
                    if a.keep:
                        os.makedirs(a.keep, exist_ok=True)
                        shutil.copy(d, os.path.join(a.keep, os.path.basename(d)))
        for kind in kinds:
            for which in ("info", "stage"):
                row = {o: n for (k, w, o), n in tally.items() if k == kind and w == which}
                print("%-7s %-5s %s" % (kind, which, dict(sorted(row.items()))))
        for kind, i, which, why, cmd in sorted(broken)[:40]:
            print("FAIL: %s copy %d through %s (%s): %s" % (kind, i, which, " ".join(cmd[1:3]),
                                                             why))
        print("%d runs, %d broke the rules (seed %d, %d copies per kind)" %
              (len(jobs), len(broken), a.seed, a.copies))
        return 1 if broken or failures else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
