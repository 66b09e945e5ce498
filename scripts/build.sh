#!/usr/bin/env bash
# Installs what is missing, then configures and builds ffibvs (Release) in build/.
# Environment: BUILD_DIR (default build), JOBS (default: number of cores), CMAKE_ARGS (extra),
# TARGETS (space-separated targets to build; default all: scripts/demo.sh builds only ffibvs),
# FFIBVS_CCACHE=1 to compile through ccache (for developers with several checkouts; set
# CCACHE_BASEDIR to their common parent so they share one cache). Off by default: a clean
# machine gains nothing from an empty cache.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
bash scripts/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc 2>/dev/null || echo 2)}
launcher=()
if [ "${FFIBVS_CCACHE:-0}" = 1 ] && command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" ${CMAKE_ARGS:-} >/dev/null
if [ -n "${TARGETS:-}" ]; then
  # shellcheck disable=SC2086  # a list of target names
  cmake --build "$BUILD_DIR" -j "$JOBS" --target ${TARGETS}
else
  cmake --build "$BUILD_DIR" -j "$JOBS"
fi
