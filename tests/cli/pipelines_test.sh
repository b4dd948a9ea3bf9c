#!/usr/bin/env bash
# End-to-end test of the Make-driven studies in pipelines/ (pipelines/README.md): dry runs show
# the dependency graph (every study from clean: simulate before identify before synthesize
# before replay before report; RUN prefixes every vibiso call; the sweep has >= 50 runs in one
# report call), then one small study (uqp-fixed-tone, 2 s) run for real: make -q is up to date
# afterwards and a dry run does nothing; touching the study file redoes everything downstream,
# touching one feedforward file only its replay and the report; -j2 gives the same files as -j1.
# The studies are run from a copy of pipelines/ in the scratch directory, so the source tree is
# never touched.
#   pipelines_test.sh VIBISO SRC
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3
VIBISO="$(realpath "$VIBISO")"
cp -r "$SRC/pipelines" "$WORK/pipelines"
P="$WORK/pipelines"
FT="$P/uqp-fixed-tone"
STUDIES="uqp-fixed-tone uqp-varying-frequency uqp-five-tones naval-mount-adjoint hampton-table1 sweep"
M=(make --no-print-directory)

# The stage of each vibiso command line of a dry run, in order, one per line ("-" for others).
stages() { awk -v v="$VIBISO" '{ s = "-"; for (i = 1; i < NF; i++) if ($i == v) { s = $(i + 1); if (s == "--quiet") s = $(i + 2); break } print s }'; }

# --- dry runs from clean: every study's graph -------------------------------------------------
for s in $STUDIES; do
  expect_exit 0 "dry run of $s from clean" -- "${M[@]}" -n -C "$P/$s" VIBISO="$VIBISO" OUT="$WORK/dry/$s"
  cp "$WORK/out" "$WORK/dry-$s.txt"
  expect_exit 0 "$s: every stage after the stages it reads, the report last" -- $PY - "$WORK/dry-$s.txt" "$VIBISO" <<'PYEOF'
import sys, shlex
lines = [shlex.split(l) for l in open(sys.argv[1]) if sys.argv[2] in l]
assert lines, "no vibiso command in the dry run"
written = {}   # file -> index of the command that writes it
for i, a in enumerate(lines):
    out = a[a.index("-o") + 1]
    assert out not in written, f"two commands write {out}"
    written[out] = i
    # Every file the command reads that the study makes was written before it.
    for x in a:
        if x in written and x != out:
            assert written[x] < i, (x, i)
stage = [next(x for x in a[a.index(sys.argv[2]) + 1:] if not x.startswith("-")) for a in lines]
order = {"simulate": 0, "identify": 1, "synthesize": 2, "lqff": 2, "replay": 3, "report": 4}
assert stage[-1] == "report" and stage.count("report") == 1, stage
# Each stage reads only files made by earlier stages; each replay's --ff by a synthesize or lqff.
for a, s in zip(lines, stage):
    ins = [x for x in a if x in written and x != a[a.index("-o") + 1]]
    if s in ("identify", "synthesize", "replay", "report"):
        assert ins, (s, "reads nothing the study made")
    assert all(order[stage[written[x]]] < order[s] for x in ins), (s, ins)
    if s == "replay":
        ff = a[a.index("--ff") + 1]
        assert ff in written and stage[written[ff]] in ("synthesize", "lqff"), (ff, "not made before")
PYEOF
done
counts=$(stages < "$WORK/dry-uqp-fixed-tone.txt" | grep -v '^-$' | sort | uniq -c | awk '{printf "%s=%s ", $2, $1}')
[[ "$counts" == "identify=1 replay=3 report=1 simulate=1 synthesize=3 " ]] && pass || fail "fixed tone stages: $counts"
sweep_replays=$(stages < "$WORK/dry-sweep.txt" | grep -c '^replay$')
sweep_inputs=$(grep " report " "$WORK/dry-sweep.txt" | tr ' ' '\n' | grep -c 'replay-.*\.h5$')
[[ $sweep_replays -ge 50 && $sweep_inputs -eq $sweep_replays ]] && pass ||
  fail "sweep: $sweep_replays replays, $sweep_inputs of them in the report call (expected >= 50, all)"

# --- RUN prefixes every vibiso call of every study -----------------------------------------------
expect_exit 0 "dry run of all studies with RUN='echo X'" -- \
  "${M[@]}" -n -C "$P" all VIBISO="$VIBISO" REPORTS="$WORK/dry" RUN='echo X'
cp "$WORK/out" "$WORK/dry-all.txt"
# (the sub-make lines name the binary too: VIBISO=...)
n_calls=$(grep -v -- "-C $P/" "$WORK/dry-all.txt" | grep -c -- "$VIBISO")
n_prefixed=$(grep -c -- "^echo X $VIBISO " "$WORK/dry-all.txt")
[[ $n_calls -gt 100 && $n_calls -eq $n_prefixed ]] && pass ||
  fail "RUN prefix: $n_prefixed of $n_calls vibiso calls start with 'echo X'"
for s in $STUDIES; do
  grep -q -- " report .* -o $WORK/dry/$s\$" "$WORK/dry-all.txt" && pass || fail "all: no report of $s into REPORTS"
done
expect_exit 2 "pipelines/Makefile refuses OUT (one study's folder)" -- "${M[@]}" -n -C "$P" all OUT="$WORK/x"
grep -q "REPORTS" "$WORK/err" && pass || fail "OUT refusal does not name REPORTS: $(cat "$WORK/err")"

# --- one small study for real ---------------------------------------------------------------------
A=(VIBISO="$VIBISO" DURATION=2 REPORT_FLAGS=--no-pdf)
O1="$WORK/r1/uqp-fixed-tone"
expect_exit 1 "make -q before the run: not up to date" -- "${M[@]}" -q -C "$FT" "${A[@]}" OUT="$O1"
expect_exit 0 "run uqp-fixed-tone (2 s) with -j1" -- "${M[@]}" -j1 -C "$FT" "${A[@]}" OUT="$O1"
[[ -f "$O1/index.html" && -f "$O1-work/replay-melms.h5" ]] && pass || fail "no report or replay after the run"
expect_exit 0 "make -q after the run: up to date" -- "${M[@]}" -q -C "$FT" "${A[@]}" OUT="$O1"
expect_exit 0 "dry run after the run" -- "${M[@]}" -n -C "$FT" "${A[@]}" OUT="$O1"
! grep -q -- "$VIBISO\|mkdir" "$WORK/out" && pass || fail "up-to-date dry run would run: $(head -c 300 "$WORK/out")"

sleep 0.05   # a newer mtime than every output, also on coarse-timestamp filesystems
touch "$FT/study.toml"
expect_exit 0 "dry run after touching study.toml" -- "${M[@]}" -n -C "$FT" "${A[@]}" OUT="$O1"
counts=$(stages < "$WORK/out" | grep -v '^-$' | sort | uniq -c | awk '{printf "%s=%s ", $2, $1}')
[[ "$counts" == "identify=1 replay=3 report=1 simulate=1 synthesize=3 " ]] && pass ||
  fail "touching study.toml redoes: $counts (expected everything)"
expect_exit 0 "rerun after touching study.toml" -- "${M[@]}" -C "$FT" "${A[@]}" OUT="$O1"

sleep 0.05
touch "$O1-work/ff-sincos.h5"
expect_exit 0 "dry run after touching ff-sincos.h5" -- "${M[@]}" -n -C "$FT" "${A[@]}" OUT="$O1"
cp "$WORK/out" "$WORK/touched-ff.txt"
counts=$(stages < "$WORK/touched-ff.txt" | grep -v '^-$' | sort | uniq -c | awk '{printf "%s=%s ", $2, $1}')
[[ "$counts" == "replay=1 report=1 " ]] && pass || fail "touching ff-sincos.h5 redoes: $counts"
grep -q -- "--ff $O1-work/ff-sincos.h5" "$WORK/touched-ff.txt" && pass || fail "not the sincos replay"

O2="$WORK/r2/uqp-fixed-tone"
expect_exit 0 "run uqp-fixed-tone (2 s) with -j2" -- "${M[@]}" -j2 -C "$FT" "${A[@]}" OUT="$O2"
expect_exit 0 "-j2 gives the same files as -j1" -- $PY - "$O1" "$O2" <<'PYEOF'
import sys, os, h5py, numpy as np
a, b = sys.argv[1], sys.argv[2]
def files(root):
    return sorted(os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs)
for x, y in ((a, b), (a + "-work", b + "-work")):
    assert files(x) == files(y), (files(x), files(y))
def datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda k, v: out.__setitem__(k, v[()]) if isinstance(v, h5py.Dataset)
                     and v.dtype.kind in "fiub" else None)
    return out
n = 0
for name in files(a + "-work"):
    if not name.endswith(".h5"):
        continue
    da, db = datasets(os.path.join(a + "-work", name)), datasets(os.path.join(b + "-work", name))
    assert da.keys() == db.keys(), name
    for k in da:
        assert np.array_equal(da[k], db[k]), (name, k)
        n += 1
# The report's tables hold the same numbers (paths differ: -j1 and -j2 ran in two folders);
# inputs.csv is the provenance, whose checksums cover each file's own paths and creation time.
for t in (f for f in files(a) if f.endswith(".csv") and not f.endswith("inputs.csv")):
    ta = open(os.path.join(a, t)).read().replace(a, "@")
    tb = open(os.path.join(b, t)).read().replace(b, "@")
    assert ta == tb, t
assert n > 20, n
PYEOF
expect_exit 0 "clean removes the study's folders" -- "${M[@]}" -C "$FT" "${A[@]}" OUT="$O2" clean
[[ ! -e "$O2" && ! -e "$O2-work" ]] && pass || fail "clean left $O2 or $O2-work"
finish
