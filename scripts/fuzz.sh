#!/usr/bin/env bash
# Runs the libFuzzer targets of the sanitizer tree (fuzz/, built by `make fuzz`) for FUZZ_TIME
# seconds each, after making their seed corpora. Usage (from `make fuzz`):
#   scripts/fuzz.sh BUILD_DIR      e.g. build-asan
# Environment:
#   FUZZ_TIME     seconds per harness (default 60)
#   FUZZ_TARGETS  harnesses to run (default "table mat wav hdf5 study set")
#   FUZZ_JOBS     harnesses run at the same time (default: the number of cores)
#   FUZZ_FLAGS    extra libFuzzer flags (e.g. "-jobs=2", "-fork=1 -ignore_crashes=1")
# Layout under BUILD_DIR/fuzz/: corpus/<harness>/ (seeds, then what the fuzzer adds; kept between
# runs, not committed), crashes/<harness>/ (libFuzzer's crash-, leak-, timeout- and oom- files),
# seeds-work/ (the files vibiso writes for the seeds), logs/<harness>.log (the fuzzer's output).
# Seeds: data/ and ../shared/data (when it exists), tests/fuzz/<harness>/ (the regression inputs),
# and a log, model, ff and replay file written by this tree's vibiso, with the replay's signals
# exported as CSV, WAV and .mat. Prints one line per harness (executions, coverage, result) and
# exits 1 if any harness found a crash, leak or timeout (its input is in crashes/<harness>/).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$(realpath -m "${1:-build-asan}")"
fuzz_time="${FUZZ_TIME:-60}"
targets="${FUZZ_TARGETS:-table mat wav hdf5 study set}"
vibiso="$build/apps/vibiso/vibiso"
out="$build/fuzz"
work="$out/seeds-work"

for h in $targets; do
  if [[ ! -x $out/fuzz_$h ]]; then
    echo "fuzz: $out/fuzz_$h is not built (known harnesses: table mat wav hdf5 study set;" \
      "the libFuzzer targets need clang and the sanitizer tree: make fuzz)" >&2
    exit 2
  fi
done

# --- seeds -------------------------------------------------------------------------------------
# Files vibiso writes: a short simulation (100 ms at 2 kHz keeps the HDF5 files small), its
# model, a sine/cosine controller, the replay, and the replay's and log's signals as CSV, WAV
# (float and 16-bit PCM) and .mat (v7.3 where matio writes it).
rm -rf "$work"
mkdir -p "$work"
(
  cd "$work"
  "$vibiso" --quiet simulate --scenario uqp-120hz --duration 0.1 -o log.h5
  "$vibiso" --quiet identify log.h5 --order 4 -o model.h5
  "$vibiso" --quiet synthesize model.h5 --method sincos -o ff.h5
  "$vibiso" --quiet replay --model model.h5 --ff ff.h5 --log log.h5 -o replay.h5
  "$vibiso" --quiet export signals replay.h5 -o replay.csv
  "$vibiso" --quiet export signals log.h5 -o log.csv
  "$vibiso" --quiet export signals replay.h5 -o replay.wav
  "$vibiso" --quiet export signals log.h5 --wav-subtype pcm16 -o log.wav
  "$vibiso" --quiet export signals replay.h5 -o replay.mat
  python3 "$root/scripts/make_mat5.py" mat5
) || { echo "fuzz: writing the seed files with $vibiso failed" >&2; exit 1; }

data_dirs=("$root/data")
[[ -d $root/../shared/data ]] && data_dirs+=("$(realpath "$root/../shared/data")")

# seed HARNESS NAME FILE [PREFIX]: copies FILE into corpus/HARNESS/NAME, after the bytes PREFIX
# (printf format), cut to the harness's seed size: longer inputs only slow the fuzzer (a 64 kB
# CSV runs at a tenth of the rate of a 4 kB one), but an HDF5 file cut short is no longer one.
seed() {
  local dir="$out/corpus/$1" max=4096
  case $1 in
    mat | wav) max=65536 ;;
    hdf5) max=1048576 ;;
  esac
  mkdir -p "$dir"
  printf "${4:-}" >"$dir/$2"
  head -c "$max" "$3" >>"$dir/$2"
}
# Every data file of a kind, found by extension in the data folders.
data_files() {
  find "${data_dirs[@]}" -type f \( "$@" \) -size -20M 2>/dev/null | sort
}

n=0
while IFS= read -r f; do
  n=$((n + 1))
  # option bytes (fuzz/table_fuzz.cc): defaults; ingest; ingest with a time column; tab + small
  # buffer; semicolon + decimal comma + ingest
  seed table "d$n-auto" "$f" '\x00\x00'
  seed table "d$n-ingest" "$f" '\x00\x08'
  seed table "d$n-small-buffer" "$f" '\x04\x04'
done < <(data_files -name '*.csv' -o -name '*.dat' -o -name '*.txt' -o -name '*.tsv')
for f in "$work"/*.csv; do
  b="$(basename "$f" .csv)"
  seed table "$b-auto" "$f" '\x00\x00'
  seed table "$b-time-ingest" "$f" '\x00\x18'
  seed table "$b-time-resample" "$f" '\x00\x38'
  seed table "$b-comma" "$f" '\x01\x0c'
done

n=0
while IFS= read -r f; do
  n=$((n + 1))
  seed mat "d$n.mat" "$f"
done < <(data_files -name '*.mat')
for f in "$work"/*.mat "$work"/mat5/*.mat; do seed mat "$(basename "$f")" "$f"; done

n=0
while IFS= read -r f; do
  n=$((n + 1))
  seed wav "d$n" "$f"
done < <(data_files -name '*.wav' -o -name '*.flac' -o -name '*.aif' -o -name '*.aiff')
for f in "$work"/*.wav; do seed wav "$(basename "$f")" "$f"; done

for f in "$work"/*.h5; do seed hdf5 "$(basename "$f")" "$f"; done
n=0
while IFS= read -r f; do
  n=$((n + 1))
  seed hdf5 "d$n.h5" "$f"
done < <(data_files -name '*.h5')

n=0
while IFS= read -r f; do
  n=$((n + 1))
  seed study "s$n.toml" "$f"
done < <(find "${data_dirs[@]}" "$root/pipelines" -type f -name '*.toml' 2>/dev/null | sort)

# --set: one seed per built-in scenario (first byte = its index in the list), each a few
# overrides of the keys docs/scenarios.md describes.
mkdir -p "$out/corpus/set"
for i in 0 1 2 3 4 5; do
  {
    printf "\\x0$i"
    printf '%s\n' 'duration_s=2' 'seed=3' 'plant.fs_hz=1000' \
      'disturbance.tones.0.frequency_hz=130' 'disturbance.tones.1.amplitude=[1, 2]' \
      'sensor_noise.rms=1e-6' 'excitation.type=prbs' 'excitation.band_hz=[5.0, 400.0]' \
      'reference.type=tachometer' 'sensor_disturbance.tones.0.phase_deg=[0.0, 10.0]'
  } >"$out/corpus/set/builtin$i"
done

# --- runs --------------------------------------------------------------------------------------
# FUZZ_JOBS harnesses at a time (default: the number of cores), each one process: a harness uses
# one core, so on a 2-core CI machine the six 30 s smoke runs take 90 s instead of 180 s.
mkdir -p "$out/logs"
jobs="${FUZZ_JOBS:-$(nproc)}"
printf 'fuzz: %s s per harness (FUZZ_TIME), %s at a time (FUZZ_JOBS), artifacts in %s/crashes/<harness>/\n' \
  "$fuzz_time" "$jobs" "$out"
# run_harness H: runs harness H, writes its one-line result to logs/H.result, and "ok" or
# "FAILED" as the result's first word.
run_harness() {
  local h=$1 log="$out/logs/$1.log" found_before found rc runs cov result
  mkdir -p "$out/corpus/$h" "$out/crashes/$h"
  found_before="$(find "$out/crashes/$h" -type f | wc -l)"
  set +e
  # Run in a scratch folder of its own: ingest writes its logs there, a crash leaves nothing
  # elsewhere, and harnesses running at the same time do not meet.
  mkdir -p "$work/run-$h"
  (cd "$work/run-$h" && "$out/fuzz_$h" -max_total_time="$fuzz_time" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$out/crashes/$h/" ${FUZZ_FLAGS:-} \
    "$out/corpus/$h" "$root/tests/fuzz/$h") >"$log" 2>&1
  rc=$?
  set -e
  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
  [[ -n $runs ]] || runs="$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')"
  cov="$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1)"
  # With -fork=N -ignore_crashes=1 (FUZZ_FLAGS) libFuzzer exits 0 after crashes; the artifacts
  # tell.
  found=$(($(find "$out/crashes/$h" -type f | wc -l) - found_before))
  if [[ $rc -eq 0 && $found -eq 0 ]]; then
    result="ok"
  elif [[ $rc -eq 0 ]]; then
    result="FAILED: $found new inputs in $out/crashes/$h/"
  else
    result="FAILED (exit $rc): $(grep -m1 -E 'ERROR: |SUMMARY: |Test unit written' "$log" || true)"
  fi
  printf 'fuzz %-6s %9s executions  %-22s %s\n' "$h" "${runs:-?}" "${cov:-cov: ?}" "$result" \
    >"$out/logs/$h.result"
}
running=0
for h in $targets; do
  if [[ $running -ge $jobs ]]; then
    wait -n || true
    running=$((running - 1))
  fi
  rm -f "$out/logs/$h.result"
  run_harness "$h" &
  running=$((running + 1))
done
wait || true
failed=()
for h in $targets; do
  if [[ -f $out/logs/$h.result ]]; then
    cat "$out/logs/$h.result"
    grep -q ' ok$' "$out/logs/$h.result" || failed+=("$h")
  else
    echo "fuzz $h: the harness's run ended without a result (see $out/logs/$h.log)"
    failed+=("$h")
  fi
done
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz: defects found by: ${failed[*]}; inputs in $out/crashes/<harness>/, output in" \
    "$out/logs/<harness>.log; replay one with $out/fuzz_<harness>_replay FILE" >&2
  exit 1
fi
