#!/usr/bin/env bash
# The command line itself (issue 19, part 2): every command's --help fits 100 columns, names
# `vibiso`, has an example and shows each default once, equal to the library's; "did you mean"
# for unknown commands and options; one usage-error format; the renamed flags' old names still
# work, with one warning line; list options take commas or repeats and leave positionals alone;
# the sample rate is `sample_rate_hz` in every JSON summary; bash and zsh completion and the man
# page list every command and flag.
source "$(dirname "$0")/lib.sh"
PY=python3
COMMANDS=(simulate ingest identify synthesize replay lqff report info lines export "export signals"
  "export controller")

# --- Help ----------------------------------------------------------------------------------------
mkdir -p "$WORK/help"
"$VIBISO" --help >"$WORK/help/top.txt" || fail "vibiso --help exits non-zero"
for c in "${COMMANDS[@]}"; do
  # shellcheck disable=SC2086  # "export signals" is two words
  "$VIBISO" $c --help >"$WORK/help/${c// /_}.txt" 2>"$WORK/err" || fail "$c --help exits non-zero"
  [[ -s $WORK/err ]] && fail "$c --help writes on stderr: $(head -c 200 "$WORK/err")"
done
# Not a terminal here: wrapped to 100 columns.
$PY - "$WORK/help" "$SRC" <<'EOF' || fail "help layout or defaults (above)"
import glob, os, re, sys
help_dir, src = sys.argv[1], sys.argv[2]
bad = []
texts = {}
for path in sorted(glob.glob(help_dir + "/*.txt")):
    name = os.path.basename(path)[:-4].replace("_", " ")
    text = open(path).read()
    texts[name] = text
    for n, line in enumerate(text.splitlines(), 1):
        if len(line) > 100:
            bad.append(f"{name} --help line {n} is {len(line)} columns: {line[:60]}...")
    usage = "Usage: vibiso" + ("" if name == "top" else " " + name)
    if usage not in text:
        bad.append(f"{name} --help: no '{usage}' line")
    if "Example" not in text:
        bad.append(f"{name} --help: no example")
    # Defaults are shown one way: "[default: X]" from CLI11, never spelled out in a description.
    flat = re.sub(r"\s+", " ", text)
    for m in re.finditer(r"(?i)default", flat):
        if flat[m.start() - 1:m.start() + 9] != "[default: ":
            bad.append(f"{name} --help writes a default by hand: ...{flat[max(0, m.start() - 50):m.end() + 20]}...")

def options(text):
    """flag -> its whole description (wrapped lines joined)."""
    out, cur = {}, None
    for line in text.splitlines():
        m = re.match(r"^  (-[^ ]+)(.*)$", line)
        if m:
            cur = m.group(1).split(",")[-1]
            out[cur] = m.group(2)
        elif cur and line.startswith(" " * 20):
            out[cur] += " " + line.strip()
        else:
            cur = None
    return out

# Every number shown as a default, with the library line that sets it: the shown value must be
# that line's value (a default of the code shown wrongly, like synthesize --mu-fraction's 0.1 for
# 0.001, fails here), and a numeric default without an entry fails too, so that a new one is
# checked when it is added.
SOURCES = {
    ("synthesize", "--taps"): ("lib/vibiso/control/adaptive/me_lms.h", r"int taps = ([^;]+);"),
    ("synthesize", "--mu-fraction"): ("lib/vibiso/control/adaptive/me_lms.h", r"mu_fraction = ([^;]+);"),
    ("synthesize", "--leakage"): ("lib/vibiso/control/adaptive/me_lms.h", r"double leakage = ([^;]+);"),
    ("synthesize", "--error-band-sections"): ("lib/vibiso/control/adaptive/me_lms.h", r"error_band_sections = ([^;]+);"),
    ("synthesize", "--normalized-mu"): ("lib/vibiso/control/adaptive/me_lms.h", r"normalized_mu = ([^;]+);"),
    ("synthesize", "--update-interval"): ("lib/vibiso/control/adaptive/frequency_tracker.h", r"update_interval_s = ([^;]+);"),
    ("synthesize", "--learning-gain"): ("lib/vibiso/control/batch/learning_gain.h", r"double gain = ([^;]+);"),
    ("synthesize", "--magnitude-floor"): ("lib/vibiso/control/batch/learning_gain.h", r"magnitude_floor = ([^;]+);"),
    ("synthesize", "--regularization"): ("lib/vibiso/control/batch/learning_gain.h", r"regularization = ([^;]+);"),
    ("synthesize", "--gain-fraction"): ("lib/vibiso/stages/synthesize_stage.h", r"kDefaultAdjointGainFraction = ([^;]+);"),
    ("synthesize", "--model-scale"): ("lib/vibiso/stages/synthesize_stage.h", r"model_scale = ([^;]+);"),
    ("synthesize", "--model-delay"): ("lib/vibiso/stages/synthesize_stage.h", r"model_delay = ([^;]+);"),
    ("identify", "--input-delay"): ("lib/vibiso/ident/identify.h", r"int input_delay = ([^;]+);"),
    ("identify", "--damping-threshold"): ("lib/vibiso/ident/identify.h", r"double damping_threshold = ([^;]+);"),
    ("identify", "--block-rows"): ("lib/vibiso/ident/identify.h", r"int block_rows = ([^;]+);"),
    ("identify", "--overlap"): ("lib/vibiso/dsp/welch.h", r"double overlap = ([^;]+);"),
    ("lines", "--max-lines"): ("lib/vibiso/ident/lines.h", r"int max_peaks = ([^;]+);"),
    ("lines", "--threshold-db"): ("lib/vibiso/ident/lines.h", r"double threshold_db = ([^;]+);"),
    ("replay", "--snapshot-interval"): ("lib/vibiso/stages/replay_stage.h", r"snapshot_interval_s = ([^;]+);"),
    ("replay", "--divergence-db"): ("lib/vibiso/stages/replay_stage.h", r"divergence_db = ([^;]+);"),
    ("replay", "--adapt-start"): ("lib/vibiso/stages/replay_stage.h", r"adapt_start_s = ([^;]+);"),
    ("report", "--max-run-figures"): ("lib/vibiso/stages/report_stage.h", r"max_run_figures = ([^;]+);"),
    ("report", "--max-points"): ("lib/vibiso/stages/report_stage.h", r"max_points = ([^;]+);"),
    ("report", "--max-psd-sensors"): ("lib/vibiso/stages/report_stage.h", r"max_psd_sensors = ([^;]+);"),
    ("report", "--figure-width"): ("lib/vibiso/report/gnuplot.h", r"double width_in = ([^;]+);"),
    ("report", "--font-size"): ("lib/vibiso/report/gnuplot.h", r"double font_pt = ([^;]+);"),
    ("lqff", "--derivatives"): ("lib/vibiso/stages/lqff_stage.h", r"int derivatives = ([^;]+);"),
    ("lqff", "--process-noise"): ("lib/vibiso/stages/lqff_stage.h", r"process_noise = ([^;]+);"),
    ("lqff", "--input-noise"): ("lib/vibiso/stages/lqff_stage.h", r"input_noise = ([^;]+);"),
    ("lqff", "--bode-points"): ("lib/vibiso/stages/lqff_stage.h", r"bode_points = ([^;]+);"),
    ("ingest", "--max-gap"): ("lib/vibiso/files/ingest/ingest.h", r"double max_gap = ([^;]+);"),
    ("ingest", "--skip-rows"): ("lib/vibiso/files/ingest/table_reader.h", r"skip_rows = ([^;]+);"),
    ("ingest", "--compression"): ("lib/vibiso/files/log_file.h", r"int compression = ([^;]+);"),
    ("ingest", "--chunk-rows"): ("lib/vibiso/files/log_file.h", r"chunk_rows = ([^;]+);"),
    ("simulate", "--compression"): ("lib/vibiso/stages/simulate_stage.h", r"int compression = ([^;]+);"),
}
# Defaults with a number inside words ("the log's, else 50"): the number must be the constant's.
EMBEDDED = {
    ("lqff", "--fs"): ("lib/vibiso/stages/lqff_stage.h", r"kLqffDefaultFs = ([^;]+);"),
    ("lqff", "--sensor-noise"): ("lib/vibiso/stages/lqff_stage.h", r"kLqffDefaultSensorNoise = ([^;]+);"),
    ("synthesize", "--plant-taps"): ("lib/vibiso/stages/synthesize_stage.h", r"kDefaultMeLmsPlantTaps = ([^;]+);"),
}
def code_value(key, table):
    path, pattern = table[key]
    m = re.search(pattern, open(os.path.join(src, path)).read())
    if not m:
        bad.append(f"{key}: no '{pattern}' in {path}")
        return None
    return float(m.group(1).strip().rstrip("f"))

checked = 0
for name, text in texts.items():
    for flag, desc in options(text).items():
        m = re.search(r"\[default: ([^\]]*)\]", desc)
        if not m:
            continue
        shown = m.group(1)
        key = (name, flag)
        if re.fullmatch(r"-?[0-9.e+-]+", shown):
            if key not in SOURCES:
                bad.append(f"{name} {flag}: numeric default {shown} has no source line in this test")
                continue
            want = code_value(key, SOURCES)
            if want is not None and float(shown) != want:
                bad.append(f"{name} {flag}: help says {shown}, the code's default is {want}")
            checked += 1
        elif key in EMBEDDED:
            want = code_value(key, EMBEDDED)
            nums = [float(x) for x in re.findall(r"(?<![\w.])-?[0-9][0-9.]*(?:e[+-]?[0-9]+)?", shown)]
            if want is not None and want not in nums:
                bad.append(f"{name} {flag}: help says '{shown}', the code's default is {want}")
            checked += 1
for key in list(SOURCES) + list(EMBEDDED):
    if key[1] not in options(texts.get(key[0], "")):
        bad.append(f"{key[0]} {key[1]}: listed here but not in its --help")
if checked < 30:
    bad.append(f"only {checked} defaults compared")
# Required options and positionals are marked.
for name, flag in [("synthesize", "--method"), ("identify", "--output"), ("replay", "--ff"),
                   ("ingest", "--inputs")]:
    if "(required)" not in options(texts[name]).get(flag, ""):
        bad.append(f"{name} {flag}: not marked (required)")
if "model FILE (required)" not in texts["synthesize"]:
    bad.append("synthesize: the model positional is not marked (required) with its type")
# Real types: no number read as TEXT.
for name, flag, want in [("simulate", "--duration", "FLOAT"), ("simulate", "--seed", "INT"),
                         ("identify", "--max-tones", "INT"), ("synthesize", "--mu-fraction", "FLOAT"),
                         ("report", "--output", "DIR"), ("identify", "--output", "FILE")]:
    if not options(texts[name]).get(flag, "").startswith(" " + want):
        bad.append(f"{name} {flag}: not typed {want}: {options(texts[name]).get(flag, '')[:40]}")
for b in bad:
    print("FAIL:", b, file=sys.stderr)
sys.exit(1 if bad else 0)
EOF
[[ $? -eq 0 ]] && pass

# --- Usage errors --------------------------------------------------------------------------------
expect_exit 2 "a mistyped command" -- "$VIBISO" simulat --scenario uqp-120hz
expect_err_line "^vibiso: usage error: unknown command 'simulat'; did you mean 'simulate'\? \(commands: simulate, ingest, .*\)$" \
  "did you mean simulate"
expect_exit 2 "a mistyped option" -- "$VIBISO" simulate --scenaro uqp-120hz -o "$WORK/x.h5"
expect_err_line "^vibiso: usage error: simulate: unknown option '--scenaro'; did you mean '--scenario'\?$" \
  "did you mean --scenario"
expect_exit 2 "a mistyped option=value" -- "$VIBISO" identify log.h5 --mehtod=okid -o "$WORK/x.h5"
expect_err_line "^vibiso: usage error: identify: unknown option '--mehtod'; did you mean '--method'\?$" \
  "did you mean --method (with =)"
expect_exit 2 "a mistyped export subcommand" -- "$VIBISO" export signalz r.h5 -o "$WORK/x.csv"
expect_err_line "^vibiso: usage error: export: unknown command 'signalz'; did you mean 'signals'\?" \
  "did you mean signals"
expect_exit 2 "an option nothing is close to" -- "$VIBISO" lines log.h5 --zzzzzzzz
expect_err_line "^vibiso: usage error: lines: unknown option '--zzzzzzzz'$" "no suggestion when none is close"
expect_exit 2 "a missing required option" -- "$VIBISO" identify log.h5
expect_err_line "^vibiso: usage error: identify: --output is required \(see vibiso identify --help\)$" \
  "CLI11's errors in vibiso's format"
# --compression out of range: the same words in both commands that write a log.
expect_exit 2 "simulate --compression 10" -- "$VIBISO" simulate --scenario uqp-120hz --compression 10 \
  -o "$WORK/x.h5"
cp "$WORK/err" "$WORK/err-sim"
expect_exit 2 "ingest --compression 10" -- "$VIBISO" ingest in.csv --inputs 1 --outputs 2 \
  --compression 10 -o "$WORK/x.h5"
sim_msg=$(sed 's/^vibiso: usage error: simulate: //; s/ (see vibiso simulate --help)$//' "$WORK/err-sim")
ing_msg=$(sed 's/^vibiso: usage error: ingest: //; s/ (see vibiso ingest --help)$//' "$WORK/err")
if [[ $sim_msg == "$ing_msg" && $sim_msg == --compression:* ]]; then pass; else
  fail "--compression 10 worded differently: '$(cat "$WORK/err-sim")' vs '$(cat "$WORK/err")'"
fi
expect_no_file "$WORK/x.h5" "refused --compression"

# --- A short study for the rest ------------------------------------------------------------------
expect_exit 0 "simulate" -- "$VIBISO" --json simulate --scenario uqp-120hz --duration 4 --seed 2 \
  -o "$WORK/log.h5"
cp "$WORK/out" "$WORK/simulate.json"
# The renamed flags: the new name, and the old one with one warning (also under --quiet).
expect_exit 0 "identify --max-tones" -- "$VIBISO" -q --json identify "$WORK/log.h5" --plant-order 38 \
  --max-tones 1 -o "$WORK/model.h5"
[[ -s $WORK/err ]] && fail "identify --max-tones -q wrote on stderr: $(head -c 200 "$WORK/err")"
cp "$WORK/out" "$WORK/identify-new.json"
expect_exit 0 "identify --tones (deprecated)" -- "$VIBISO" -q --json identify "$WORK/log.h5" \
  --plant-order 38 --tones 1 -o "$WORK/model-old.h5"
cp "$WORK/out" "$WORK/identify.json"
expect_err_line "^vibiso: warning: identify --tones is deprecated and will be removed in the next release; use --max-tones$" \
  "identify --tones warning"
# The same model either way (the JSON summaries, but for the output's name).
same_json() {
  $PY -c "
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for j in (a, b): j.pop('output', None)
sys.exit(0 if a == b and a else 1)" "$1" "$2"
}
same_json "$WORK/identify-new.json" "$WORK/identify.json" && pass ||
  fail "identify --tones and --max-tones give different models"
expect_exit 2 "identify --window (deprecated) is still parsed" -- "$VIBISO" -q identify \
  "$WORK/log.h5" --method frf --window nosuch -o "$WORK/bad.h5"
grep -q "^vibiso: warning: identify --window is deprecated.*use --welch-window$" "$WORK/err" && pass ||
  fail "identify --window: no deprecation line: $(cat "$WORK/err")"
grep -q "^vibiso: usage error: .*--welch-window" "$WORK/err" && pass ||
  fail "identify --window nosuch: the error does not name --welch-window: $(cat "$WORK/err")"
expect_exit 0 "lqff --model (deprecated)" -- "$VIBISO" -q lqff --model sdof -o "$WORK/lqff-old.h5"
expect_err_line "^vibiso: warning: lqff --model is deprecated and will be removed in the next release; use --plant-model$" \
  "lqff --model warning"
expect_exit 0 "lqff --plant-model" -- "$VIBISO" -q lqff --plant-model sdof -o "$WORK/lqff.h5"

# List options: commas or repeats; a following positional is not swallowed.
expect_exit 0 "synthesize --frequencies repeated before the model" -- "$VIBISO" -q --json synthesize \
  --frequencies 120 --frequencies 240 "$WORK/model.h5" --method fdcb -o "$WORK/ff-rep.h5"
cp "$WORK/out" "$WORK/synthesize.json"
expect_exit 0 "synthesize --frequencies comma list before the model" -- "$VIBISO" -q --json synthesize \
  --frequencies 120,240 "$WORK/model.h5" --method fdcb -o "$WORK/ff-comma.h5"
cp "$WORK/out" "$WORK/synthesize-comma.json"
same_json "$WORK/synthesize.json" "$WORK/synthesize-comma.json" && pass ||
  fail "--frequencies 120 --frequencies 240 and 120,240 give different designs"
$PY -c "import json,sys; assert json.load(open(sys.argv[1]))['frequencies_hz'] == [120, 240]" \
  "$WORK/synthesize.json" && pass || fail "--frequencies 120 --frequencies 240: not [120, 240]"
expect_exit 2 "space-separated values" -- "$VIBISO" synthesize --frequencies 120 240 "$WORK/model.h5" \
  --method fdcb -o "$WORK/bad.h5"
grep -q "Could not convert" "$WORK/err" && fail "space-separated list: CLI11's 'Could not convert'"
expect_err_line "^vibiso: usage error: synthesize: unexpected argument" "space-separated list refused plainly"
expect_exit 0 "lines --channels repeated before the log" -- "$VIBISO" --json lines --channels 1 \
  --channels 2 "$WORK/log.h5" --max-lines 3
cp "$WORK/out" "$WORK/lines.json"
$PY -c "import json,sys; j=json.load(open(sys.argv[1])); assert len(j['channels']) == 2, j['channels']" \
  "$WORK/lines.json" && pass || fail "lines --channels 1 --channels 2: not two channels"

# --- JSON: one key for the sample rate and one for the record length -----------------------------------------------------------
expect_exit 0 "replay" -- "$VIBISO" -q --json replay --model "$WORK/model.h5" --ff "$WORK/ff-rep.h5" \
  --log "$WORK/log.h5" --tones 120 --tones 240 -o "$WORK/replay.h5"
cp "$WORK/out" "$WORK/replay.json"
"$VIBISO" --json info "$WORK/log.h5" >"$WORK/info.json"
"$VIBISO" --json lqff --plant-model sdof -o "$WORK/lqff2.h5" >"$WORK/lqff.json" 2>/dev/null
"$VIBISO" --json simulate --list >"$WORK/list.json"
$PY - "$WORK" <<'EOF' && pass || fail "sample rate keys (above)"
import json, sys
w = sys.argv[1]
bad = []
def walk(j, path, found):
    if isinstance(j, dict):
        for k, v in j.items():
            if k == "fs_hz":
                bad.append(f"{path}: key fs_hz")
            if k == "sample_rate_hz":
                found.append(v)
            walk(v, path + "." + k, found)
    elif isinstance(j, list):
        for v in j:
            walk(v, path, found)
for name in ["simulate", "identify", "synthesize", "lines", "replay", "info", "lqff", "list"]:
    j = json.load(open(f"{w}/{name}.json"))
    found = []
    walk(j, name, found)
    if not found:
        bad.append(f"{name}: no sample_rate_hz")
    elif name not in ("lqff", "list") and any(abs(v - found[0]) > 0 for v in found if v):
        bad.append(f"{name}: sample rates {found}")
    # The record's length: n_samples, not samples / rows / record_samples.
    if name in ("simulate", "identify", "lines", "replay", "info"):
        if not isinstance(j.get("n_samples"), int) or j["n_samples"] <= 0:
            bad.append(f"{name}: no n_samples")
        for k in ("rows", "record_samples"):
            if k in j:
                bad.append(f"{name}: key {k}")
j = json.load(open(f"{w}/replay.json"))
if j["n_samples"] != json.load(open(f"{w}/simulate.json"))["n_samples"]:
    bad.append(f"replay n_samples {j['n_samples']} is not the log's")
for b in bad:
    print("FAIL:", b, file=sys.stderr)
sys.exit(1 if bad else 0)
EOF

# --- Completion and man page ---------------------------------------------------------------------
"$VIBISO" completion bash >"$WORK/vibiso.bash" || fail "vibiso completion bash"
"$VIBISO" completion zsh >"$WORK/_vibiso" || fail "vibiso completion zsh"
"$VIBISO" man >"$WORK/vibiso.1" || fail "vibiso man"
bash -n "$WORK/vibiso.bash" && pass || fail "the bash completion is not valid bash"
if command -v zsh >/dev/null; then
  zsh -n "$WORK/_vibiso" && pass || fail "the zsh completion is not valid zsh"
else
  echo "note: zsh is not installed; its completion is checked as text only"
fi
# The build's copies (installed with the binary) are the same text.
share="$(dirname "$VIBISO")/share"
for f in vibiso.bash _vibiso vibiso.1; do
  if [[ -f $share/$f ]]; then cmp -s "$share/$f" "$WORK/$f" && pass || fail "$share/$f differs from the binary's"; fi
done
# Every command and every visible flag of its --help is offered, by the bash function itself.
# shellcheck disable=SC1091
source "$WORK/vibiso.bash"
complete_words() {  # the words offered after "vibiso ARGS... CUR"
  COMP_WORDS=(vibiso "$@"); COMP_CWORD=$(($# )); COMPREPLY=(); _vibiso; printf '%s\n' "${COMPREPLY[@]}"
}
top=$(complete_words "")
for c in simulate ingest identify synthesize replay lqff report info lines export; do
  grep -qx "$c" <<<"$top" && pass || fail "bash completion does not offer '$c'"
  grep -q "^_vibiso_$c() {" "$WORK/_vibiso" && pass || fail "zsh completion has no function for $c"
  grep -q "^\.SS \"vibiso $c\"" "$WORK/vibiso.1" && pass || fail "man page has no section for $c"
done
grep -qx completion <<<"$top" && fail "bash completion offers the hidden 'completion' command"
[[ $(complete_words export s) == signals ]] && pass || fail "bash completion: export s -> signals"
[[ $(complete_words identify --method "") == $'clearbox\nokid\nfrf\nn4sid' ]] && pass ||
  fail "bash completion: identify --method choices: $(complete_words identify --method "" | tr '\n' ' ')"
for c in "${COMMANDS[@]}"; do
  flags=$(grep -oE '^  (-[a-z],)?--[a-z0-9-]+' "$WORK/help/${c// /_}.txt" | sed 's/^  //; s/,/ /')
  # shellcheck disable=SC2086
  offered=$(complete_words $c -)
  for fl in $flags; do
    grep -qx -- "$fl" <<<"$offered" || fail "bash completion of '$c -' does not offer $fl"
    grep -q -- "'\*\?$fl\[" "$WORK/_vibiso" || fail "zsh completion does not list $fl ($c)"
    grep -qF -- "\\fB$(sed 's/-/\\-/g' <<<"$fl")\\fR" "$WORK/vibiso.1" || fail "man page does not list $fl ($c)"
  done
  pass
done
# Deprecated names are accepted, not advertised.
for old in "--tones\[" "--window\[" ; do
  sed -n '/^_vibiso_identify()/,/^}/p' "$WORK/_vibiso" | grep -q -- "'$old" && fail "zsh completion lists the deprecated identify $old"
done
grep -q -- "--tones" <<<"$(complete_words identify -)" && fail "bash completion offers the deprecated identify --tones"
# The man page renders without warnings.
if command -v groff >/dev/null; then
  groff -man -Tutf8 -ww -z "$WORK/vibiso.1" 2>"$WORK/groff.err"
  [[ -s $WORK/groff.err ]] && fail "groff warns on the man page: $(head -c 300 "$WORK/groff.err")" || pass
  if command -v man >/dev/null; then
    MANWIDTH=100 man -l "$WORK/vibiso.1" 2>/dev/null | grep -q "vibiso synthesize" && pass ||
      fail "man -l does not render the synthesize section"
  fi
else
  grep -q '^\.TH VIBISO 1' "$WORK/vibiso.1" && pass || fail "man page: no .TH line"
fi
finish
