#!/usr/bin/env bash
# Resource bounds (issue 18): work that needs more memory or disk than is available is refused up
# front, in one line naming the option and the estimate, with exit 2 (memory: ask for less) or 5
# (disk), and nothing written. VIBISO_MEMORY_LIMIT / VIBISO_DISK_LIMIT stand for a small machine;
# the same commands succeed under a generous limit, so the checks do not refuse everything.
#   resources_test.sh VIBISO SRC
source "$(dirname "$0")/lib.sh" "$@"
[[ "$VIBISO" == /* ]] || VIBISO="$PWD/$VIBISO"
cd "$WORK" || exit 1

expect_exit 0 "simulate" -- "$VIBISO" -q simulate --scenario uqp-120hz --duration 3 -o log.h5
expect_exit 0 "identify" -- "$VIBISO" -q identify log.h5 --order 10 -o model.h5
before=$(sha256sum log.h5 model.h5)

# --- simulate: memory for the log, disk for the file ------------------------------------------
expect_exit 2 "simulate over the memory limit" -- \
  env VIBISO_MEMORY_LIMIT=50M "$VIBISO" simulate --scenario uqp-120hz --duration 100 -o big.h5
expect_err_line "^vibiso: usage error: simulate: a log of 100.0 s at 2000.0 Hz needs about 60 MB of memory; 50 MB is available \(shorten --duration" \
  "simulate memory: the option, the estimate and what is available"
expect_no_file big.h5 "simulate memory"
expect_exit 0 "simulate under a generous memory limit" -- \
  env VIBISO_MEMORY_LIMIT=1G "$VIBISO" -q simulate --scenario uqp-120hz --duration 100 -o big.h5
rm -f big.h5
expect_exit 5 "simulate over the disk limit" -- \
  env VIBISO_DISK_LIMIT=10M "$VIBISO" simulate --scenario uqp-120hz --duration 100 -o big.h5
expect_err_line "^vibiso: output error: simulate: a log of 100.0 s at 2000.0 Hz needs about 40 MB of disk for big.h5; 10 MB is free" \
  "simulate disk: the estimate and the path"
expect_no_file big.h5 "simulate disk"
expect_exit 2 "a malformed limit" -- \
  env VIBISO_MEMORY_LIMIT=lots "$VIBISO" simulate --scenario uqp-120hz --duration 1 -o big.h5
expect_err_line "^vibiso: usage error: VIBISO_MEMORY_LIMIT: expected a size in bytes .* got 'lots'$" "a malformed limit is named"
expect_exit 0 "simulate --list is not a simulation: no check" -- env VIBISO_MEMORY_LIMIT=1 "$VIBISO" simulate --list

# --- identify: the regression of each method ----------------------------------------------------
expect_exit 2 "clearbox order over the memory limit" -- \
  env VIBISO_MEMORY_LIMIT=100M "$VIBISO" identify log.h5 --order 200 -o m.h5
expect_err_line "identify: --order 200 \(ARX with 2400 regressors; 6000 samples.*\) needs about 204 MB of memory; 100 MB is available \(lower --order" \
  "clearbox: the order and the estimate"
expect_no_file m.h5 "clearbox memory"
expect_exit 2 "okid order over the memory limit" -- \
  env VIBISO_MEMORY_LIMIT=50M "$VIBISO" identify log.h5 --method okid --order 200 -o m.h5
expect_err_line "identify: observer order 200 \(--order; 2406 regressors.* needs about 92.6 MB of memory; 50 MB" "okid: the order"
# A record too short for the order keeps its own, more precise error (exit 3).
expect_exit 3 "an order too large for the record" -- \
  env VIBISO_MEMORY_LIMIT=100M "$VIBISO" identify log.h5 --order 1000 -o m.h5
expect_err_line "too few samples for ARX order 1000" "too short a record is said as such"
expect_exit 2 "n4sid block rows over the memory limit" -- \
  env VIBISO_MEMORY_LIMIT=10M "$VIBISO" identify log.h5 --method n4sid --block-rows 100 -o m.h5
expect_err_line "identify: --block-rows 100 \(2400 stacked lags.* needs about 138 MB of memory; 10 MB" "n4sid: the block rows"
expect_exit 2 "frf segment over the memory limit" -- \
  env VIBISO_MEMORY_LIMIT=1M "$VIBISO" identify log.h5 --method frf --segment-length 4096 -o m.h5
expect_err_line "identify: --segment-length 4096 .* needs about [0-9.]+ MB of memory; 1 MB" "frf: the segment length"
expect_no_file m.h5 "identify memory"
expect_exit 0 "identify under a generous limit" -- \
  env VIBISO_MEMORY_LIMIT=1G "$VIBISO" -q identify log.h5 --order 10 -o m.h5

# --- ingest: --resample's output on disk --------------------------------------------------------
printf 'time,a,b\n0,1,2\n0.001,2,3\n0.002,1,1\n10000,1,1\n' >gap.csv
expect_exit 5 "ingest --resample over the disk limit" -- \
  env VIBISO_DISK_LIMIT=1M "$VIBISO" ingest gap.csv --time-column time --fs 1000 --resample \
  --allow-gaps --inputs a --outputs b -o r.h5
expect_err_line "ingest: --resample at 1000 Hz over 10000 s of gap.csv \(1e\+07 rows\) x 2 channels needs about 160 MB of disk for r.h5; 1 MB is free .*lower --fs" \
  "ingest: the rate, the span and the estimate"
expect_no_file r.h5 "ingest disk"
printf 'time,a,b\n0,1,2\n0.001,2,3\n0.002,1,1\n10,1,1\n' >short_gap.csv
expect_exit 0 "ingest --resample of 10 s under the same limit" -- \
  env VIBISO_DISK_LIMIT=1M "$VIBISO" -q ingest short_gap.csv --time-column time --fs 1000 --resample \
  --allow-gaps --inputs a --outputs b -o r.h5

# --- synthesize and lines -----------------------------------------------------------------------
expect_exit 2 "adjoint period over the memory limit" -- \
  env VIBISO_MEMORY_LIMIT=1M "$VIBISO" synthesize model.h5 --method adjoint --period 100000 -o ff.h5
expect_err_line "synthesize: --method adjoint with --period 100000 \(6 actuators, 6 sensors\) needs about 134 MB of memory" \
  "adjoint: the period"
expect_exit 2 "melms taps over the memory limit" -- \
  env VIBISO_MEMORY_LIMIT=1M "$VIBISO" synthesize model.h5 --method melms --taps 100000 -o ff.h5
expect_err_line "synthesize: --method melms with --taps 100000 .* needs about [0-9.]+ MB of memory" "melms: the taps"
expect_exit 2 "basis count over the memory limit" -- \
  env VIBISO_MEMORY_LIMIT=1M "$VIBISO" synthesize model.h5 --method basis --basis-count 1000 -o ff.h5
expect_err_line "synthesize: --method basis with --basis-count 1000 .* needs about [0-9.]+ MB of memory" "basis: the count"
expect_no_file ff.h5 "synthesize memory"
expect_exit 0 "adjoint under a generous limit" -- \
  env VIBISO_MEMORY_LIMIT=1G "$VIBISO" -q synthesize model.h5 --method adjoint --period 50 -o ff.h5
expect_exit 2 "lines --envelope over the memory limit" -- \
  env VIBISO_MEMORY_LIMIT=1M "$VIBISO" lines log.h5 --envelope 50:150
expect_err_line "lines: --envelope on 6 sensor\(s\) of 6000 samples needs about [0-9.]+ MB of memory; 1 MB .*--channels" \
  "lines: the envelope"
expect_exit 0 "lines --envelope on one sensor under a generous limit" -- \
  env VIBISO_MEMORY_LIMIT=1G "$VIBISO" -q lines log.h5 --envelope 50:150 --channels 1

[[ "$(sha256sum log.h5 model.h5)" == "$before" ]] && pass || fail "an input changed"
finish
