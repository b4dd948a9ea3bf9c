#!/usr/bin/env bash
# bench/arx_peers.sh BUILD_DIR: the ARX workload of issue 3 beside its peers, in one session.
#
# Runs, alternating, REPEAT times each (default 3):
#   BUILD_DIR/bench/arx_fit N P random   vs  /usr/bin/python3 ../shared/peers/arx_numpy.py N P
#   BUILD_DIR/bench/arx_fit N P plant    vs  N=.. P=.. octave-cli -q ../shared/peers/arx_octave.m
# and prints each tool's own timing of the fit (median) and the ratios. The peers' data: numpy
# fits independent normal u and y; Octave a simulated 12-state plant with a 120 Hz tone, which
# arx_fit's 'plant' data mirrors. Needs the peers installed: scripts/install-deps.sh --peers.
# Environment: N (default 100000), P (default 20), REPEAT (default 3), PEERS (default
# ../shared/peers beside the project).
set -euo pipefail
BUILD="${1:?usage: bench/arx_peers.sh BUILD_DIR}"
HERE="$(cd "$(dirname "$0")" && pwd)"
PEERS="${PEERS:-$HERE/../../shared/peers}"
N="${N:-100000}"; P="${P:-20}"; REPEAT="${REPEAT:-3}"
FIT="$BUILD/bench/arx_fit"
[[ -x "$FIT" ]] || { echo "arx_peers.sh: $FIT not found; build with -DVIBISO_BUILD_BENCH=ON" >&2; exit 2; }
[[ -f "$PEERS/arx_numpy.py" ]] || { echo "arx_peers.sh: peers not found in $PEERS" >&2; exit 2; }
secs() { sed -E 's/.*: ([0-9.]+) s.*/\1/'; }
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
echo "# ARX order $P, 6 x 6, N = $N; $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
have_octave=0; command -v octave-cli >/dev/null && have_octave=1
for ((i = 0; i < REPEAT; i++)); do
  "$FIT" "$N" "$P" random | tee -a "$tmp/raw" | secs >>"$tmp/vr"
  /usr/bin/python3 "$PEERS/arx_numpy.py" "$N" "$P" | tee -a "$tmp/raw" | secs >>"$tmp/np"
  "$FIT" "$N" "$P" plant | tee -a "$tmp/raw" | secs >>"$tmp/vp"
  if [[ $have_octave == 1 ]]; then
    N="$N" P="$P" octave-cli -q "$PEERS/arx_octave.m" 2>/dev/null | grep "octave arx" | tee -a "$tmp/raw" | secs >>"$tmp/oc"
  fi
done
vr=$(median <"$tmp/vr"); np=$(median <"$tmp/np"); vp=$(median <"$tmp/vp")
echo
echo "median fit time: vibiso (random) $vr s, numpy lstsq $np s -> numpy / vibiso = $(awk -v a="$np" -v b="$vr" 'BEGIN{printf "%.1f", a/b}')"
if [[ $have_octave == 1 ]]; then
  oc=$(median <"$tmp/oc")
  echo "median fit time: vibiso (plant)  $vp s, Octave arx  $oc s -> Octave / vibiso = $(awk -v a="$oc" -v b="$vp" 'BEGIN{printf "%.1f", a/b}')"
else
  echo "octave-cli not installed: Octave column skipped (scripts/install-deps.sh --peers)"
fi
