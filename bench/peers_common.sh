# Sourced by bench/*_peers.sh: what each comparison with the peers sets up the same way.
#   peers_setup SCRIPT BINARY PEER_FILE  checks that BUILD_DIR's bench BINARY and the peers'
#                                        PEER_FILE are there (exit 2 naming SCRIPT otherwise),
#                                        makes the scratch folder $tmp (removed on exit) and sets
#                                        have_octave to 1 when octave-cli is installed, else 0
#   median                               the median of the numbers on stdin, one a line
#   ratio A B                            A / B with one decimal
#   machine                              "N cores, CPU model, load L1 L5 L15" for a header line
# Expects HERE (the bench folder) and sets PEERS (default ../shared/peers beside the project).
PEERS="${PEERS:-$HERE/../../shared/peers}"

peers_setup() {
  [[ -x "$2" ]] || { echo "$1: $2 not found; build with -DVIBISO_BUILD_BENCH=ON" >&2; exit 2; }
  [[ -f "$PEERS/$3" ]] || { echo "$1: peers not found in $PEERS" >&2; exit 2; }
  tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
  have_octave=0; command -v octave-cli >/dev/null && have_octave=1
  return 0
}
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", a / b }'; }
machine() {
  echo "$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
}
