#!/usr/bin/env bash
# Installs the Debian 12 packages vibiso builds, tests and benchmarks with.
# Called by `make demo`, `make test` and .ci/run; does nothing when all are present.
# Uses sudo only when not root. Set VIBISO_SKIP_DEPS=1 to skip entirely.
# Options (any combination):
#   --peers    also the peer tools of the cross-checks (SciPy, Octave with its control package)
#   --browser  also chromium and poppler-utils, for the report's headless-browser test
#              (tests/cli/browser_test.sh: screenshots, overflow check, print to PDF); without
#              them that test is skipped
set -euo pipefail
[[ "${VIBISO_SKIP_DEPS:-0}" == 1 ]] && exit 0

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libfftw3-dev libhdf5-dev libceres-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev libtomlplusplus-dev libmatio-dev zlib1g-dev
  libsndfile1-dev libssl-dev nlohmann-json3-dev libnlopt-dev liblapack-dev libblas-dev
  python3 python3-numpy python3-h5py time gnuplot-nox ccache clang libclang-rt-14-dev
  # tests/cli/help_test.sh runs the zsh completion through zsh -n and the man page through
  # groff and man
  zsh groff-base man-db
)
for option in "$@"; do
  case "$option" in
    --peers) packages+=(python3-scipy octave octave-control) ;;
    --browser) packages+=(chromium poppler-utils) ;;
    *) echo "install-deps: unknown option $option (expected --peers or --browser)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
((${#missing[@]} == 0)) && exit 0

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
[[ "$(id -u)" -ne 0 ]] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
