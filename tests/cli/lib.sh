# Helpers sourced by the CLI test scripts: VIBISO (binary), SRC (source tree), WORK (scratch).
set -uo pipefail
VIBISO="$1"
SRC="$2"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
FAILS=0
PASSES=0

fail() { echo "FAIL: $*" >&2; FAILS=$((FAILS + 1)); }
pass() { PASSES=$((PASSES + 1)); }

# expect_exit CODE DESCRIPTION -- CMD...: runs CMD, checks its exit code; stderr in $WORK/err.
expect_exit() {
  local want="$1" what="$2"; shift 3
  "$@" >"$WORK/out" 2>"$WORK/err"
  local got=$?
  if [[ $got -ne $want ]]; then
    fail "$what: exit $got, expected $want; stderr: $(head -c 400 "$WORK/err")"
  else
    pass
  fi
}

# expect_err_line PATTERN DESCRIPTION: stderr is exactly one line and matches PATTERN (grep -E).
expect_err_line() {
  local pat="$1" what="$2"
  local n; n=$(wc -l <"$WORK/err")
  if [[ $n -ne 1 ]]; then fail "$what: expected one stderr line, got $n: $(head -c 400 "$WORK/err")"; return; fi
  grep -Eq -- "$pat" "$WORK/err" || { fail "$what: stderr '$(cat "$WORK/err")' does not match /$pat/"; return; }
  pass
}

# expect_no_file PATH DESCRIPTION: neither PATH nor any PATH.tmp.* exists.
expect_no_file() {
  if compgen -G "$1*" >/dev/null; then fail "$2: left $(ls "$1"*)"; else pass; fi
}

finish() {
  echo "$PASSES passed, $FAILS failed"
  [[ $FAILS -eq 0 ]]
}
