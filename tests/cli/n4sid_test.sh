#!/usr/bin/env bash
# End-to-end test of `vibiso identify --method n4sid`: a small simulated log, the documented JSON
# keys (docs/cli.md), the /n4sid group read by h5py alone (docs/hdf5-schema.md), a later stage
# using the model, and one-line errors naming the option.
#   n4sid_test.sh VIBISO SRC
source "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3

expect_exit 0 "simulate random-mimo-small" -- \
  "$VIBISO" -q simulate --scenario random-mimo-small -o "$WORK/small.h5"
expect_exit 0 "n4sid on random-mimo-small" -- \
  "$VIBISO" --json identify "$WORK/small.h5" --method n4sid --block-rows 10 --plant-order 8 \
  -o "$WORK/n4sid.h5"
cp "$WORK/out" "$WORK/n4sid.json"
expect_exit 0 "n4sid JSON has the documented keys" -- $PY - "$WORK/n4sid.json" <<'PYEOF'
import json, sys
top = json.load(open(sys.argv[1]))
j = top["n4sid"]
assert j["block_rows"] == 10 and 1 <= j["order"] <= 8, j
assert len(j["singular_values"]) >= j["order"] and j["order_rule"], j
for k in ("input_condition", "regressor_condition", "observer_spectral_radius", "modes"):
    assert k in j, k
assert j["observer_spectral_radius"] < 1, j
# The log holds a disturbance tone, so the free run explains most but not all of y.
outs = top["validation"]["outputs"]
assert len(outs) == 2 and all(o["free_run_fit_pct"] > 50 for o in outs), outs
assert all(o["one_step_fit_pct"] > o["free_run_fit_pct"] for o in outs), outs
assert top["method"] == "n4sid", top["method"]
PYEOF
expect_exit 0 "n4sid summary on stderr" -- \
  "$VIBISO" identify "$WORK/small.h5" --method n4sid --block-rows 10 --model-order 6 \
  -o "$WORK/n4sid6.h5"
grep -q "n4sid: 10 block rows; order 6 (given)" "$WORK/err" && pass || \
  fail "n4sid summary: $(head -c 300 "$WORK/err")"
grep -q "free-run" "$WORK/err" && pass || fail "n4sid summary has no fit table"
expect_exit 0 "h5py reads the n4sid model" -- $PY - "$WORK/n4sid.h5" <<'PYEOF'
import sys, h5py
f = h5py.File(sys.argv[1], "r"); g = f["n4sid"]; n = int(g.attrs["order"])
assert f.attrs["method"] == "n4sid"
assert g["model/A"].shape == (n, n) and g["observer_gain"].shape == (n, 2)
assert g["model/B"].shape == (n, 2) and g["model/C"].shape == (2, n)
assert int(g.attrs["block_rows"]) == 10
PYEOF
expect_exit 0 "synthesize reads the n4sid state space" -- \
  "$VIBISO" -q synthesize "$WORK/n4sid.h5" --method melms --log "$WORK/small.h5" -o "$WORK/ff.h5"

# Errors: one line naming the option.
expect_exit 2 "n4sid with --order" -- \
  "$VIBISO" identify "$WORK/small.h5" --method n4sid --order 4 -o "$WORK/bad.h5"
expect_err_line "--model-order" "n4sid --order refusal names --model-order"
expect_exit 2 "n4sid order above (s - 1) q" -- \
  "$VIBISO" identify "$WORK/small.h5" --method n4sid --block-rows 3 --model-order 5 -o "$WORK/bad.h5"
expect_err_line "--model-order 5 exceeds" "order bound names --model-order"
expect_exit 3 "n4sid with too many block rows" -- \
  "$VIBISO" identify "$WORK/small.h5" --method n4sid --block-rows 100000 -o "$WORK/bad.h5"
expect_err_line "--block-rows" "record too short names --block-rows"
[[ ! -e "$WORK/bad.h5" ]] && pass || fail "a failed identify left a model file"
finish
