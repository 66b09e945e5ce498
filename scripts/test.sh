#!/usr/bin/env bash
# The test command: install what is missing, build, run every test with CTest.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
bash scripts/build.sh
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc 2>/dev/null || echo 2)}
cd "$BUILD_DIR"
ctest --output-on-failure -j "$JOBS" "$@"
