#!/usr/bin/env bash
# Installs, builds and runs every test; prints CTest's summary.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure -j2 --timeout 600
