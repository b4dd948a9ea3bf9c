#!/usr/bin/env bash
# The measured records of ../shared/data and a recorded-style log through ingest, info, identify
# and lines (and, for the recorded-style log, synthesize and replay), with `--json` on every
# call; each record's summaries, one per line, go to OUTDIR/<record>.jsonl. Compare two binaries
# with
#   scripts/json_measured_snapshot.sh OLD_VIBISO before/ && scripts/json_measured_snapshot.sh NEW_VIBISO after/
#   python3 scripts/json_compare.py before/ after/
# The recorded-style log is the simulated uqp-120hz log written out as a DAQ would (CSV, no
# truth), with a 0.5 V offset and a drift of 0.05 V/s added to every geophone.
# Usage: scripts/json_measured_snapshot.sh VIBISO_BINARY OUTDIR
set -uo pipefail
out="$(mkdir -p "$2" && realpath "$2")"
root="$(cd "$(dirname "$0")/.." && pwd)"
data="$root/../shared/data/external"
scratch=/tmp/vibiso-json-measured
rm -rf "$scratch"
mkdir -p "$scratch"
trap 'rm -rf "$scratch"' EXIT
# The binary runs from a fixed path, so the command lines recorded as provenance agree.
mkdir -p "$scratch/bin"
cp "$1" "$scratch/bin/vibiso"
vibiso="$scratch/bin/vibiso"
PY=/usr/bin/python3
V() { "$vibiso" --json "$@" 2>/dev/null; }  # failures are summaries too (their exit is in the log)
collect() { $PY "$root/scripts/json_objects.py"; }  # the JSON objects on stdin, one per line
{
  V ingest "$data/daisy-dryer/dryer.dat" --fs 1 --inputs 1 --outputs 2 -o "$scratch/dryer.h5"
  V info "$scratch/dryer.h5"
  V identify "$scratch/dryer.h5" --method clearbox --order 4 -o "$scratch/dryer-cb.h5"
  V identify "$scratch/dryer.h5" --method okid --plant-order 6 -o "$scratch/dryer-okid.h5"
  V identify "$scratch/dryer.h5" --method frf -o "$scratch/dryer-frf.h5"
} | collect > "$out/dryer.jsonl"
{
  V ingest "$data/daisy-cd-player-arm/CD_player_arm.dat" --fs 1 --inputs 1,2 --outputs 3,4 \
    -o "$scratch/cd.h5"
  V identify "$scratch/cd.h5" --method clearbox --order 2 -o "$scratch/cd-cb.h5"
  V identify "$scratch/cd.h5" --method okid --plant-order 4 -o "$scratch/cd-okid.h5"
} | collect > "$out/cd-player-arm.jsonl"
{
  V ingest "$data/cwru-bearing-or007/cwru_130_OR007at6_0hp_12k_DE_FE_first60000.csv" \
    --fs 12000 --inputs none --outputs 1,2 -o "$scratch/cwru.h5"
  V info "$scratch/cwru.h5"
  V identify "$scratch/cwru.h5" --method clearbox --order 8 -o "$scratch/cwru-cb.h5"
  V lines "$scratch/cwru.h5"
  V lines "$scratch/cwru.h5" --envelope 2400:3800
} | collect > "$out/cwru.jsonl"
{
  "$vibiso" -q simulate --scenario uqp-120hz --duration 8 -o "$scratch/sim.h5"
  $PY - "$scratch/sim.h5" "$scratch/daq.csv" <<'PYEOF'
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    u, y, x = f["u"][()], f["y"][()], f["x"][()]
    fs = f["y"].attrs["sample_rate_hz"]
t = np.arange(len(y)) / fs
y = y + 0.5 + 0.05 * t[:, None]
cols = np.hstack([u, y, x])
names = [f"u{i+1}" for i in range(u.shape[1])] + [f"y{i+1}" for i in range(y.shape[1])] + ["x1"]
np.savetxt(sys.argv[2], cols, delimiter=",", header=",".join(names), comments="", fmt="%.9g")
PYEOF
  V ingest "$scratch/daq.csv" --fs 2000 --inputs 1-6 --outputs 7-12 --reference 13 \
    -o "$scratch/daq.h5"
  V info "$scratch/daq.h5"
  V identify "$scratch/daq.h5" --plant-order 38 --max-tones 1 -o "$scratch/daq-model.h5"
  V synthesize "$scratch/daq-model.h5" --method sincos -o "$scratch/daq-ff.h5"
  V replay --model "$scratch/daq-model.h5" --ff "$scratch/daq-ff.h5" --log "$scratch/daq.h5" \
    -o "$scratch/daq-replay.h5"
} | collect > "$out/recorded-style.jsonl"
for f in "$out"/*.jsonl; do echo "$(basename "$f" .jsonl): $(wc -l < "$f") JSON summaries" >&2; done
