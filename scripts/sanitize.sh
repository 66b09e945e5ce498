#!/usr/bin/env bash
# The sanitizer suite: builds the whole project (gcc, -O1 -g, AddressSanitizer +
# UndefinedBehaviorSanitizer, benchmarks off) in build-asan/ and runs every CTest test with the
# sanitizers set to abort on the first error. docs/hardening.md explains the results.
#
# Environment:
#   BUILD_DIR   build directory (default build-asan; never build/)
#   JOBS        build parallelism (default 1: the machine is shared)
#   CTEST_JOBS  test parallelism (default 1)
#   NICE        nice level of the build and the tests (default 10)
#   CTEST_ARGS  extra ctest arguments (e.g. "-R Io" or "-LE timing")
#   SKIP_DEPS=1 do not run scripts/install-deps.sh
# Exit code: ctest's (0: every test passed without a sanitizer report).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
[ "${SKIP_DEPS:-0}" = 1 ] || bash scripts/install-deps.sh

BUILD_DIR=${BUILD_DIR:-build-asan}
JOBS=${JOBS:-1}
CTEST_JOBS=${CTEST_JOBS:-1}
NICE=${NICE:-10}
if [ "$(basename "$BUILD_DIR")" = build ]; then
  echo "sanitize: refusing to use build/ (the normal build); pick another BUILD_DIR" >&2
  exit 2
fi

san="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
nice -n "$NICE" cmake -S . -B "$BUILD_DIR" -G Ninja \
  -DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" \
  -DCMAKE_CXX_FLAGS="$san" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DFFIBVS_BUILD_TESTS=ON -DFFIBVS_BUILD_BENCH=OFF -DFFIBVS_BUILD_FUZZ=OFF >/dev/null

# Sanitizer run-time options: stop at the first report, with a stack trace, and fail the test.
# (gtest_discover_tests runs each test binary at build time, so these apply to the build too.)
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_init_order=1:check_initialization_order=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:abort_on_error=1:print_stacktrace=1}

start=$(date +%s)
nice -n "$NICE" cmake --build "$BUILD_DIR" -j "$JOBS"
built=$(date +%s)
echo "sanitize: build took $((built - start)) s"

cd "$BUILD_DIR"
set +e
# shellcheck disable=SC2086
nice -n "$NICE" ctest --output-on-failure -j "$CTEST_JOBS" ${CTEST_ARGS:-}
rc=$?
set -e
echo "sanitize: ctest took $(( $(date +%s) - built )) s, exit code $rc"
exit $rc
