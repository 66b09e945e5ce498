#!/usr/bin/env bash
# Installs every Debian 12 package ffibvs needs to build, test and report.
# Idempotent: packages already present are skipped, and `apt-get update` runs only
# when something must be installed. Run as root (or with sudo available).
# Extra package names as arguments are installed too (scripts/fuzz.sh: clang and its runtime).
set -euo pipefail

packages=(
  build-essential g++ cmake pkg-config ninja-build git ccache
  libeigen3-dev libceres-dev
  libopencv-dev libopencv-contrib-dev
  libsundials-dev
  libfccp-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-matplotlib python3-numpy
  slurm-wlm munge  # scripts/slurm_selftest.sh: a single-node Slurm cluster (docs/cluster.md)
  "$@"
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps: not root and no sudo; install these packages: ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
