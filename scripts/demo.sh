#!/usr/bin/env bash
# The default study: the UQP with a 120 Hz shaker disturbance is simulated, the plant and the
# disturbance identified with the clear box, the three time-domain controllers of Agrawal & Chen
# 2004 (multiple-error LMS, clear-box sine/cosine, clear-box adaptive basis) set up from the
# model, replayed against the plant, and reported. The study is defined once, in
# pipelines/uqp-fixed-tone/ (study.toml + Makefile); this script runs it into OUTPUT_DIR.
# Usage: scripts/demo.sh VIBISO_BINARY OUTPUT_DIR [make arguments, e.g. DURATION=5 or -B]
# OUTPUT_DIR gets the report (index.html, report.md, figures/, tables/); OUTPUT_DIR-work the
# log, model, feedforward and replay files. A second run redoes only what changed.
set -euo pipefail
[[ $# -ge 2 ]] || { echo "usage: $0 VIBISO_BINARY OUTPUT_DIR [make arguments]" >&2; exit 2; }
root="$(cd "$(dirname "$0")/.." && pwd)"
vibiso="$(realpath "$1")"
out="$(realpath -m "$2")"
shift 2
jobs="$(nproc 2>/dev/null || echo 2)"
# `vibiso report` replaces only an earlier report folder: a folder from the demo of earlier
# versions (log.h5, report.md, no index.html) is moved aside, not deleted.
if [[ -d $out && ! -e $out/index.html && -n "$(ls -A "$out")" ]]; then
  old="$out.before-$(date +%Y%m%d-%H%M%S)"
  mv "$out" "$old"
  echo "demo: moved the earlier $out (not a report folder) to $old" >&2
fi
make --no-print-directory -C "$root/pipelines/uqp-fixed-tone" -j "$jobs" \
  VIBISO="$vibiso" OUT="$out" VIBISO_FLAGS= "$@" all
echo "demo: report written to $out/index.html (report.md, figures/ and tables/ beside it;" \
  "the log, model, feedforward and replay files are in $out-work/)"
