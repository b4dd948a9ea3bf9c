#!/usr/bin/env bash
# Runs the demo study and one study per paper with `--json` on every vibiso call and writes each
# call's JSON summary, one per line, to OUTDIR/<study>.jsonl. Used to show that a change leaves
# the figures alone: run it with the binary before and after, then
#   python3 scripts/json_compare.py BEFORE_DIR AFTER_DIR
# Usage: scripts/json_snapshot.sh VIBISO_BINARY OUTDIR [STUDY...]
# (default studies: uqp-fixed-tone (the demo; Agrawal & Chen sec. 4), uqp-five-tones
# (frequency-domain clear box, QP), naval-mount-adjoint (Hätönen et al.), hampton-table1
# (Hampton et al.)). Work files go to /tmp/vibiso-json-snapshot, removed afterwards.
set -euo pipefail
vibiso="$(realpath "$1")"
out="$(mkdir -p "$2" && realpath "$2")"
shift 2
studies=("$@")
((${#studies[@]})) || studies=(uqp-fixed-tone uqp-five-tones naval-mount-adjoint hampton-table1)
root="$(cd "$(dirname "$0")/.." && pwd)"
# A fixed scratch folder, so the paths in the summaries are the same in every run.
scratch=/tmp/vibiso-json-snapshot
rm -rf "$scratch"
mkdir -p "$scratch"
trap 'rm -rf "$scratch"' EXIT
for s in "${studies[@]}"; do
  # -j1: the calls' order, and so the lines' order, is fixed. The report step's own output is
  # not JSON; only the JSON objects in the output are kept.
  make -s -C "$root/pipelines/$s" -j1 all VIBISO="$vibiso" VIBISO_FLAGS=--json \
    OUT="$scratch/$s" WORK="$scratch/$s-work" REPORT_FLAGS=--no-pdf \
    | python3 "$root/scripts/json_objects.py" > "$out/$s.jsonl"
  echo "$s: $(wc -l < "$out/$s.jsonl") JSON summaries" >&2
done
