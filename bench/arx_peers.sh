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
source "$HERE/peers_common.sh"
N="${N:-100000}"; P="${P:-20}"
peers_setup arx_fit arx_numpy.py
FIT="$bench"
secs() { sed -E 's/.*: ([0-9.]+) s.*/\1/'; }
echo "# ARX order $P, 6 x 6, N = $N; $(machine)"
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
echo "median fit time: vibiso (random) $vr s, numpy lstsq $np s -> numpy / vibiso = $(ratio "$np" "$vr")"
if [[ $have_octave == 1 ]]; then
  oc=$(median <"$tmp/oc")
  echo "median fit time: vibiso (plant)  $vp s, Octave arx  $oc s -> Octave / vibiso = $(ratio "$oc" "$vp")"
else
  octave_skipped
fi
