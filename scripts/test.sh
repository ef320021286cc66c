#!/usr/bin/env bash
# Installs, builds and runs every test; prints CTest's summary. Then the whole
# suite again under AddressSanitizer + UndefinedBehaviorSanitizer in
# build-asan/ (scripts/sanitize.sh: about 19 minutes on 2 cores from a fresh
# clone; SCADAS_SANITIZE=0 skips it), then each libFuzzer target for
# SCADAS_FUZZ_SECONDS (default 60) in a clang build (scripts/fuzz.sh;
# SCADAS_FUZZ_SECONDS=0 skips it).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# setup.sh builds only the scadas binary: the test targets, benchmarks and
# the rest of the tree are built here.
cmake --build build -j2
ctest --test-dir build --output-on-failure -j2 --timeout 600
if [ "${SCADAS_SANITIZE:-1}" != "0" ]; then
  bash scripts/sanitize.sh
fi
if [ "${SCADAS_FUZZ_SECONDS:-60}" != "0" ]; then
  bash scripts/fuzz.sh
fi
