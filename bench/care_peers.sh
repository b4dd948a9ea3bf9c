#!/usr/bin/env bash
# bench/care_peers.sh BUILD_DIR: SolveCare on the peers' random CARE beside scipy and Octave.
#
# For each n in SIZES (default "50 100 200"), m = M (default 6), runs alternating REPEAT times
# (default 3):
#   BUILD_DIR/bench/riccati_bench --solve n m               (vibiso: Schur + Newton refinement)
#   /usr/bin/python3 PEERS/care_scipy.py n m 5              (scipy solve_continuous_are)
#   NS=n NI=m octave-cli -q PEERS/care_octave.m             (Octave control care, SLICOT SB02OD)
# Each tool times its own solves (one warm-up, then the mean of 5) and prints
# "<tool> care n=.. m=..: T ms, relative residual r" with r = ||res||_F / ||X||_F; this script
# prints the medians, the residuals and the ratios. vibiso solves exactly scipy's matrices
# (bench/peers/make_care_case.py writes them); Octave draws its own with randn('seed', 1), a
# different instance of the same distribution.
# Environment: SIZES, M, REPEAT, PEERS (default ../shared/peers beside the project).
set -euo pipefail
BUILD="${1:?usage: bench/care_peers.sh BUILD_DIR}"
HERE="$(cd "$(dirname "$0")" && pwd)"
source "$HERE/peers_common.sh"
SIZES="${SIZES:-50 100 200}"; M="${M:-6}"
PY=/usr/bin/python3
peers_setup riccati_bench care_scipy.py
BENCH="$bench"
ms() { sed -E 's/.*: ([0-9.]+) ms.*/\1/'; }
resid() { sed -E 's/^[^:]*: [0-9.]+ ms, relative residual ([0-9a-zA-Z.+-]+).*/\1/'; }
export VIBISO_CARE_CASE_DIR="$tmp"
echo "# CARE, Q = I, R = I, m = $M; $(machine)"
echo "# BLAS/LAPACK: $(readlink -f /usr/lib/x86_64-linux-gnu/liblapack.so.3 2>/dev/null || echo unknown)"
for n in $SIZES; do
  "$PY" "$HERE/peers/make_care_case.py" "$n" "$M" "$tmp/care_${n}_${M}.txt"
  for ((i = 0; i < REPEAT; i++)); do
    "$BENCH" --solve "$n" "$M" | tee -a "$tmp/raw" >"$tmp/last"
    ms <"$tmp/last" >>"$tmp/v$n"; resid <"$tmp/last" >"$tmp/vr$n"
    "$PY" "$PEERS/care_scipy.py" "$n" "$M" 5 | tee -a "$tmp/raw" >"$tmp/last"
    ms <"$tmp/last" >>"$tmp/s$n"; resid <"$tmp/last" >"$tmp/sr$n"
    if [[ $have_octave == 1 ]]; then
      NS="$n" NI="$M" octave-cli -q "$PEERS/care_octave.m" 2>/dev/null | grep "octave care" |
        tee -a "$tmp/raw" >"$tmp/last"
      ms <"$tmp/last" >>"$tmp/o$n"; resid <"$tmp/last" >"$tmp/or$n"
    fi
  done
done
echo
for n in $SIZES; do
  v=$(median <"$tmp/v$n"); s=$(median <"$tmp/s$n")
  echo "n=$n m=$M median: vibiso $v ms (relative residual $(cat "$tmp/vr$n")), scipy $s ms ($(cat "$tmp/sr$n")) -> scipy / vibiso = $(ratio "$s" "$v")"
  if [[ $have_octave == 1 ]]; then
    o=$(median <"$tmp/o$n")
    echo "n=$n m=$M median: vibiso $v ms, Octave $o ms ($(cat "$tmp/or$n"), its own random instance) -> Octave / vibiso = $(ratio "$o" "$v")"
  fi
done
[[ $have_octave == 1 ]] || octave_skipped
