#!/usr/bin/env bash
# Crash-safe outputs (issue 18): a long `vibiso simulate`, `ingest` (of a big CSV made here) and
# `report` are killed with SIGKILL at random points (seeded), with and without an earlier output
# in place. After each kill: no output, or the earlier one unchanged, or a complete new one (the
# kill came after the final rename); the inputs' sha256 unchanged; then a rerun succeeds, says on
# stderr that it removed the temporary when one was left (the rerun is a short run of the same
# command to the same target), and nothing `*.tmp.*` / `*.old.*`
# remains. SIGINT and SIGTERM once each for every command: the interrupted run dies of the
# signal and leaves no temporary file at all (a report's temporary folder is removed by the next
# report, with the note); these signals are sent as soon as the temporary exists.
#
# Timing: each command's size is calibrated so one run takes about RUN_SECONDS, and kill points
# are random fractions of the measured run time, so the test holds in the slower sanitizer
# build too (with fewer kill points when runs stay long).
#   kill_test.sh VIBISO SRC    (env: KILL_TEST_SEED, KILL_POINTS)
source "$(dirname "$0")/lib.sh" "$@"
[[ "$VIBISO" == /* ]] || VIBISO="$PWD/$VIBISO"
cd "$WORK" || exit 1
PY=/usr/bin/python3
RANDOM=${KILL_TEST_SEED:-18}
KILL_POINTS=${KILL_POINTS:-3}
RUN_SECONDS=1.2       # target wall time of one run
BUDGET_SECONDS=5      # per command: the kill points cost about one run each
T_START=$(date +%s.%N)

now() { date +%s.%N; }
secs_since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.3f", b - a }'; }
# scale BASE MEASURED: BASE * RUN_SECONDS / MEASURED, at least BASE.
scale() { awk -v b="$1" -v t="$2" -v r="$RUN_SECONDS" 'BEGIN { x = b * r / (t > 0.01 ? t : 0.01); printf "%d", (x < b ? b : x) }'; }

# timed CMD...: runs CMD to completion (must succeed); sets ELAPSED (s).
timed() {
  local t0; t0=$(now)
  "$@" >"$WORK/timed.out" 2>"$WORK/timed.err" || fail "timed run failed: $* : $(head -c 300 "$WORK/timed.err")"
  ELAPSED=$(secs_since "$t0")
}

# run_time CMD...: sets T to the shorter of the run just made (ELAPSED) and one more of CMD: a
# first run pays for cold caches, and the machine's load varies; an overestimate would put the
# kill points after the end.
run_time() {
  local first="$ELAPSED"
  timed "$@"
  T=$(awk -v a="$first" -v b="$ELAPSED" 'BEGIN { printf "%.3f", a < b ? a : b }')
}

# tree_hash PATH: one hash of a file, or of every file (names and contents) in a folder.
tree_hash() {
  if [[ -d "$1" ]]; then (cd "$1" && find . -type f | LC_ALL=C sort | xargs sha256sum | sha256sum)
  elif [[ -e "$1" ]]; then sha256sum <"$1"
  else echo absent; fi
}

# leftovers TARGET: the temporaries and moved-aside copies beside TARGET.
leftovers() { compgen -G "$1.tmp.*"; compgen -G "$1.old.*"; }

# Runs CMD... in the background and sends SIG after FRACTION of T seconds; waits for it and for
# the children it had (gnuplot keeps running after a SIGKILL of its parent). Sets STATUS.
kill_at() {
  local sig="$1" delay="$2"; shift 2
  "$@" >"$WORK/killed.out" 2>"$WORK/killed.err" &
  local pid=$!
  sleep "$delay"
  local kids; kids=$(pgrep -P "$pid" 2>/dev/null)
  kill -s "$sig" "$pid" 2>/dev/null
  { wait "$pid"; } 2>/dev/null  # without bash's "Killed" line
  STATUS=$?
  local k tries
  for k in $kids; do
    tries=0
    while ((tries++ < 200)) && kill -0 "$k" 2>/dev/null; do sleep 0.05; done
  done
}

# signal_when_writing SIG TARGET CMD...: runs CMD in the background and sends SIG as soon as
# its temporary beside TARGET exists (so the signal certainly lands while the output is being
# written, however fast or slow the build); waits for it. Sets STATUS.
signal_when_writing() {
  local sig="$1" target="$2"; shift 2
  "$@" >"$WORK/killed.out" 2>"$WORK/killed.err" &
  local pid=$! tries=0
  while ((tries++ < 3000)) && kill -0 "$pid" 2>/dev/null && ! compgen -G "$target.tmp.*" >/dev/null; do
    sleep 0.01
  done
  local kids; kids=$(pgrep -P "$pid" 2>/dev/null)
  kill -s "$sig" "$pid" 2>/dev/null
  { wait "$pid"; } 2>/dev/null
  STATUS=$?
  local k
  for k in $kids; do
    tries=0
    while ((tries++ < 200)) && kill -0 "$k" 2>/dev/null; do sleep 0.05; done
  done
}

# DEFAULT_SIGINT CMD...: CMD with SIGINT at its default action (bash starts the background jobs
# of a script with SIGINT ignored, and vibiso then leaves it ignored). An exec, so $! is CMD's.
DEFAULT_SIGINT=("$PY" -c 'import os, signal, sys
signal.signal(signal.SIGINT, signal.SIG_DFL)
os.execv(sys.argv[1], sys.argv[1:])')

# complete TARGET KIND: TARGET is a whole output (an HDF5 file vibiso reads, or a report folder
# with the reference file list).
complete() {
  case "$2" in
    h5 | h5-rerun) "$VIBISO" -q info "$1" >/dev/null 2>&1 ;;
    report) [[ "$(cd "$1" 2>/dev/null && find . -type f | LC_ALL=C sort)" == "$REPORT_FILES" ]] ;;
    report-rerun) [[ "$(cd "$1" 2>/dev/null && find . -type f | LC_ALL=C sort)" == "$RERUN_FILES" ]] ;;
  esac
}

# kill_points NAME TARGET KIND -- CMD...: the SIGKILL rounds for one command. Even rounds start
# with no target, odd rounds with the previous rerun's output as the earlier one. T (CMD's
# measured run time) and RERUN (a short run of the same command to the same target, which must
# clean up after the killed one) must be set.
kill_points() {
  local name="$1" target="$2" kind="$3" inputs_before; shift 4
  inputs_before=$(input_hashes)
  local points=$KILL_POINTS
  local afford; afford=$(awk -v t="$T" -v b="$BUDGET_SECONDS" 'BEGIN { printf "%d", b / t }')
  ((afford < points)) && points=$afford
  ((points < 1)) && points=1
  local i frac delay earlier left
  for ((i = 0; i < points; i++)); do
    ((i % 2 == 0)) && rm -rf "$target"
    earlier=$(tree_hash "$target")
    frac=$((5 + RANDOM % 86))  # 5 % .. 90 % of a run
    delay=$(awk -v t="$T" -v f="$frac" 'BEGIN { printf "%.3f", t * f / 100 }')
    kill_at KILL "$delay" "$@"
    KILLS_TRIED+=("$name@${frac}%")
    [[ "$(input_hashes)" == "$inputs_before" ]] && pass || fail "$name killed at $frac %: an input changed"
    local now_hash; now_hash=$(tree_hash "$target")
    if [[ "$now_hash" == "$earlier" ]]; then
      pass  # no output (none before), or the earlier one unchanged
    elif [[ -e "$target" ]] && complete "$target" "$kind"; then
      pass  # killed after the final rename: the new output is whole
      COMPLETED+=("$name@${frac}%")
    else
      fail "$name killed at $frac % (exit $STATUS): output neither absent/earlier nor complete: $(ls -d "$target"* 2>&1)"
    fi
    left=$(compgen -G "$target.tmp.*")
    expect_exit 0 "$name rerun after a kill at $frac %" -- "${RERUN[@]}"
    if [[ -n "$left" ]]; then
      LEFT_COUNT=$((LEFT_COUNT + 1))
      grep -q "note: removed .*\.tmp\..*no longer runs" "$WORK/err" && pass \
        || fail "$name rerun: no note about the stale temporary $left: $(head -c 300 "$WORK/err")"
    fi
    [[ -z "$(leftovers "$target")" ]] && pass || fail "$name rerun left $(leftovers "$target")"
    complete "$target" "$kind-rerun" && pass || fail "$name rerun: output incomplete"
    [[ "$(input_hashes)" == "$inputs_before" ]] && pass || fail "$name rerun: an input changed"
  done
}

# interrupt NAME TARGET SIG EXIT -- CMD...: SIG while the output is being written: the run dies
# of SIG (exit EXIT from the shell), and no temporary file is left.
interrupt() {
  local name="$1" target="$2" sig="$3" want="$4"; shift 5
  local inputs_before; inputs_before=$(input_hashes)
  rm -rf "$target"
  signal_when_writing "$sig" "$target" "$@"
  [[ $STATUS -eq $want ]] && pass || fail "$name SIG$sig: exit $STATUS, expected $want (died of the signal)"
  [[ ! -e "$target" ]] && pass || fail "$name SIG$sig: left an output $(ls -d "$target")"
  local files; files=$(for f in $(leftovers "$target"); do [[ -f "$f" ]] && echo "$f"; done)
  [[ -z "$files" ]] && pass || fail "$name SIG$sig: left the temporary file(s) $files"
  [[ "$(input_hashes)" == "$inputs_before" ]] && pass || fail "$name SIG$sig: an input changed"
  local folders; folders=$(leftovers "$target")
  expect_exit 0 "$name rerun after SIG$sig" -- "${RERUN[@]}"
  if [[ -n "$folders" ]]; then
    grep -q "note: removed .*\.tmp\." "$WORK/err" && pass || fail "$name rerun after SIG$sig: no note for $folders"
  fi
  [[ -z "$(leftovers "$target")" ]] && pass || fail "$name rerun after SIG$sig left $(leftovers "$target")"
}

KILLS_TRIED=()
COMPLETED=()
LEFT_COUNT=0

# --- simulate ---------------------------------------------------------------------------------
input_hashes() { echo none; }
# Calibrated in up to three steps (start-up costs make a short run's rate misleading); the last
# measured run gives T.
SIM_DURATION=20
for ((step = 0; step < 3; step++)); do
    SIM=("$VIBISO" simulate --scenario uqp-120hz --duration "$SIM_DURATION" -o sim.h5)
  timed "${SIM[@]}"
  awk -v t="$ELAPSED" -v r="$RUN_SECONDS" 'BEGIN { exit !(t >= 0.7 * r) }' && break
  SIM_DURATION=$(scale "$SIM_DURATION" "$ELAPSED")
done
run_time "${SIM[@]}"
RERUN=("$VIBISO" simulate --scenario uqp-120hz --duration 1 -o sim.h5)
echo "simulate --duration $SIM_DURATION: $T s per run (calibrated at $(secs_since "$T_START") s)"
kill_points simulate sim.h5 h5 -- "${SIM[@]}"
interrupt simulate sim.h5 INT 130 -- "${DEFAULT_SIGINT[@]}" "${SIM[@]}"
interrupt simulate sim.h5 TERM 143 -- "${SIM[@]}"

# --- ingest of a big CSV ----------------------------------------------------------------------
awk 'BEGIN { srand(18); for (i = 0; i < 65536; i++) printf "%.6f,%.6f,%.6f\n", rand() - 0.5, rand() - 0.5, rand() - 0.5 }' >blk.csv
input_hashes() { sha256sum big.csv; }
ING=("$VIBISO" ingest big.csv --fs 1000 --inputs 1 --outputs 2,3 -o ing.h5)
copies=16
for ((step = 0; step < 3; step++)); do
  for ((i = 0; i < copies; i++)); do cat blk.csv; done >big.csv
  timed "${ING[@]}"
  awk -v t="$ELAPSED" -v r="$RUN_SECONDS" 'BEGIN { exit !(t >= 0.7 * r) }' && break
  copies=$(scale "$copies" "$ELAPSED")
  ((copies > 256)) && copies=256  # at most 16.8 M rows (0.5 GB)
done
head -n 1000 blk.csv >small.csv
rm -f blk.csv
run_time "${ING[@]}"
RERUN=("$VIBISO" ingest small.csv --fs 1000 --inputs 1 --outputs 2,3 -o ing.h5)
echo "ingest of $((copies * 65536)) rows: $T s per run (calibrated at $(secs_since "$T_START") s)"
kill_points ingest ing.h5 h5 -- "${ING[@]}"
interrupt ingest ing.h5 INT 130 -- "${DEFAULT_SIGINT[@]}" "${ING[@]}"
interrupt ingest ing.h5 TERM 143 -- "${ING[@]}"
rm -f big.csv

# --- report -----------------------------------------------------------------------------------
if command -v gnuplot >/dev/null; then
  "$VIBISO" -q simulate --scenario uqp-120hz --duration 6 -o log.h5 \
    && "$VIBISO" -q identify log.h5 --order 20 -o model.h5 \
    && "$VIBISO" -q synthesize model.h5 --method sincos -o sincos.h5 \
    && "$VIBISO" -q replay --model model.h5 --ff sincos.h5 --log log.h5 -o run.h5 \
    && pass || fail "report inputs"
  input_hashes() { sha256sum log.h5 model.h5 sincos.h5 run.h5; }
  REP=("$VIBISO" report run.h5 model.h5 sincos.h5 -o rep)
  timed "${REP[@]}"
  run_time "${REP[@]}"
  REPORT_FILES=$(cd rep && find . -type f | LC_ALL=C sort)
  RERUN=("$VIBISO" report sincos.h5 -o rep)
  "${RERUN[@]}" >/dev/null 2>&1 || fail "short report"
  RERUN_FILES=$(cd rep && find . -type f | LC_ALL=C sort)
  echo "report: $T s per run (calibrated at $(secs_since "$T_START") s)"
  kill_points report rep report -- "${REP[@]}"
  interrupt report rep INT 130 -- "${DEFAULT_SIGINT[@]}" "${REP[@]}"
  interrupt report rep TERM 143 -- "${REP[@]}"

  # A kill between the report's two renames leaves the earlier report only as rep.old.<pid>:
  # the next report restores it before replacing it, and a report that fails afterwards leaves
  # it in place.
  rm -rf rep.old.* && "${REP[@]}" >/dev/null 2>&1
  earlier=$(tree_hash rep)
  dead=$(bash -c 'echo $$')  # a pid that no longer runs
  mv rep "rep.old.$dead"
  expect_exit 3 "report of a missing input after a kill between the renames" -- \
    "$VIBISO" report nope.h5 -o rep
  grep -q "note: restored rep from rep.old.$dead" "$WORK/err" && pass \
    || fail "no note about restoring the earlier report: $(cat "$WORK/err")"
  [[ "$(tree_hash rep)" == "$earlier" ]] && pass || fail "the earlier report was not restored unchanged"
  [[ -z "$(leftovers rep)" ]] && pass || fail "left $(leftovers rep)"
else
  echo "skip: gnuplot (Debian gnuplot-nox) not installed; the report was not killed"
fi

echo "kill points (command@fraction of a run): ${KILLS_TRIED[*]}"
echo "completed before the kill: ${COMPLETED[*]:-none}; temporaries left and removed by the rerun: $LEFT_COUNT"
echo "total $(secs_since "$T_START") s"
finish
