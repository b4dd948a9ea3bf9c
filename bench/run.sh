#!/usr/bin/env bash
# bench/run.sh BUILD_DIR: `vibiso ingest` throughput against the plain numpy + h5py way.
#
# Builds nothing: BUILD_DIR must hold apps/vibiso/vibiso (and, if built with
# -DVIBISO_BUILD_BENCH=ON, bench/ingest_bench, which is run too). For each CSV size it makes the
# file with bench/make_csv.py if it is missing (cached in $VIBISO_BENCH_DIR, default
# ${TMPDIR:-/tmp}/vibiso-bench), then times both whole commands with /usr/bin/time -v,
# alternating them, and reports the median wall time, MB/s (1 MB = 1e6 bytes of CSV) and peak
# resident memory of each, and the speed ratio.
#
# Environment: VIBISO_BENCH_SIZES (MB, default "50 200"), VIBISO_BENCH_REPEAT (default 3),
# VIBISO_BENCH_DIR, VIBISO_BENCH_GBENCH=0 to skip the Google Benchmark program.
set -euo pipefail

BUILD="${1:?usage: bench/run.sh BUILD_DIR}"
HERE="$(cd "$(dirname "$0")" && pwd)"
VIBISO="$BUILD/apps/vibiso/vibiso"
GBENCH="$BUILD/bench/ingest_bench"
PY=/usr/bin/python3
SIZES="${VIBISO_BENCH_SIZES:-50 200}"
REPEAT="${VIBISO_BENCH_REPEAT:-3}"
DIR="${VIBISO_BENCH_DIR:-${TMPDIR:-/tmp}/vibiso-bench}"

[[ -x "$VIBISO" ]] || { echo "bench/run.sh: $VIBISO not found; build first (make bench)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "bench/run.sh: /usr/bin/time is needed (apt-get install time)" >&2; exit 2; }
mkdir -p "$DIR"
OUT="$(mktemp -d "$DIR/run.XXXXXX")"
trap 'rm -rf "$OUT"' EXIT

U=u1,u2,u3,u4,u5,u6
Y=y1,y2,y3,y4,y5,y6
X=x1

# measure CMD...: runs CMD under /usr/bin/time -v; prints "wall_seconds peak_rss_kB".
measure() {
  if ! /usr/bin/time -v "$@" >/dev/null 2>"$OUT/time"; then
    cat "$OUT/time" >&2
    exit 1
  fi
  awk -F': ' '
    /Elapsed \(wall clock\) time/ {
      n = split($2, p, ":"); s = 0
      for (i = 1; i <= n; i++) s = s * 60 + p[i]
      wall = s
    }
    /Maximum resident set size/ { rss = $2 }
    END { printf "%.3f %d\n", wall, rss }' "$OUT/time"
}

median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }

echo "# vibiso ingest benchmark"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), load average now: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "vibiso:  $("$VIBISO" --version)   peer: numpy $("$PY" -c 'import numpy; print(numpy.__version__)') + h5py $("$PY" -c 'import h5py; print(h5py.__version__)')"
echo "repeats: $REPEAT (medians shown)"
echo
printf "%-8s %-9s %-8s %-8s %-9s %-10s\n" "CSV_MB" "rows" "tool" "wall_s" "MB/s" "peak_RSS_MB"

summary=()
for mb in $SIZES; do
  csv="$DIR/ingest_${mb}MB.csv"
  [[ -f "$csv" ]] || "$PY" "$HERE/make_csv.py" --mb "$mb" -o "$csv"
  bytes=$(stat -c %s "$csv")
  rows=$(( $(wc -l <"$csv") - 1 ))
  : >"$OUT/vibiso.w"; : >"$OUT/vibiso.m"; : >"$OUT/numpy.w"; : >"$OUT/numpy.m"
  for ((i = 0; i < REPEAT; i++)); do
    read -r w m < <(measure "$VIBISO" --quiet ingest "$csv" --fs 5000 --inputs $U --outputs $Y \
      --reference $X -o "$OUT/vibiso.h5")
    echo "$w" >>"$OUT/vibiso.w"; echo "$m" >>"$OUT/vibiso.m"; rm -f "$OUT/vibiso.h5"
    read -r w m < <(measure "$PY" "$HERE/peers/ingest_numpy.py" "$csv" --fs 5000 --inputs $U \
      --outputs $Y --reference $X -o "$OUT/numpy.h5")
    echo "$w" >>"$OUT/numpy.w"; echo "$m" >>"$OUT/numpy.m"; rm -f "$OUT/numpy.h5"
  done
  for tool in vibiso numpy; do
    w=$(median <"$OUT/$tool.w")
    m=$(median <"$OUT/$tool.m")
    rate=$(awk -v b="$bytes" -v w="$w" 'BEGIN { printf "%.1f", b / 1e6 / w }')
    printf "%-8.1f %-9d %-8s %-8.2f %-9s %-10.1f\n" "$(awk -v b="$bytes" 'BEGIN{print b/1e6}')" \
      "$rows" "$tool" "$w" "$rate" "$(awk -v m="$m" 'BEGIN { print m / 1024 }')"
    eval "rate_$tool=$rate"
  done
  summary+=("$(awk -v a="$rate_vibiso" -v b="$rate_numpy" -v mb="$mb" \
    'BEGIN { printf "%s MB: vibiso / numpy speed ratio %.2f", mb, a / b }')")
done
echo
printf '%s\n' "${summary[@]}"

if [[ -x "$GBENCH" && "${VIBISO_BENCH_GBENCH:-1}" != 0 ]]; then
  first=$(echo $SIZES | cut -d' ' -f1)
  echo
  echo "# Google Benchmark ($GBENCH on ingest_${first}MB.csv)"
  VIBISO_BENCH_CSV="$DIR/ingest_${first}MB.csv" "$GBENCH" --benchmark_repetitions="$REPEAT" \
    --benchmark_report_aggregates_only=true 2>&1 | grep -E "^(BM_|Benchmark|---)" || true
fi

echo
echo "reproduce one measurement:"
echo "  /usr/bin/time -v $VIBISO --quiet ingest $DIR/ingest_<MB>MB.csv --fs 5000 --inputs $U --outputs $Y --reference $X -o out.h5"
echo "  /usr/bin/time -v $PY bench/peers/ingest_numpy.py $DIR/ingest_<MB>MB.csv --fs 5000 --inputs $U --outputs $Y --reference $X -o peer.h5"
