#!/usr/bin/env bash
# The main job: install what is missing, build, and run the demo on the bundled default config.
# Arguments are passed to `ffibvs demo` (see `build/bin/ffibvs demo --help`).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
bash scripts/build.sh
BUILD_DIR=${BUILD_DIR:-build}
exec "$BUILD_DIR/bin/ffibvs" demo --config configs/default.toml "$@"
