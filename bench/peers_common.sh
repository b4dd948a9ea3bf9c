# Sourced by bench/*_peers.sh: what each comparison with the peers sets up the same way.
#   peers_setup BINARY PEER_FILE  checks that BUILD's bench BINARY (its path in $bench) and the
#                                 peers' PEER_FILE are there (exit 2 naming the script
#                                 otherwise), makes the scratch folder $tmp (removed on exit)
#                                 and sets have_octave to 1 when octave-cli is installed, else 0
#   octave_skipped                the line saying the Octave column was skipped
#   median                        the median of the numbers on stdin, one a line
#   ratio A B                     A / B with one decimal
#   machine                       "N cores, CPU model, load L1 L5 L15" for a header line
# Expects HERE (the bench folder) and BUILD (the build folder); sets PEERS (default
# ../shared/peers beside the project) and REPEAT (default 3: the runs of each tool).
PEERS="${PEERS:-$HERE/../../shared/peers}"
REPEAT="${REPEAT:-3}"

peers_setup() {
  bench="$BUILD/bench/$1"
  local script="${0##*/}"
  [[ -x "$bench" ]] || { echo "$script: $bench not found; build with -DVIBISO_BUILD_BENCH=ON" >&2; exit 2; }
  [[ -f "$PEERS/$2" ]] || { echo "$script: peers not found in $PEERS" >&2; exit 2; }
  tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
  have_octave=0; command -v octave-cli >/dev/null && have_octave=1
  return 0
}
octave_skipped() { echo "octave-cli not installed: Octave column skipped (scripts/install-deps.sh --peers)"; }
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", a / b }'; }
machine() {
  echo "$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
}
