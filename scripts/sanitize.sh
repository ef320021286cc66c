#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer:
# configures build-asan/ with gcc and -fsanitize=address,undefined (any UB
# report fails the test that caused it), builds it and runs ctest there.
#   bash scripts/sanitize.sh            build + every test
#   bash scripts/sanitize.sh -R agent   extra arguments go to ctest
#   SCADAS_SANITIZE_TARGETS="agent_test fault_test" bash scripts/sanitize.sh -R "Agent|Faults"
#                                       build only those targets (a quick look)
# scripts/test.sh (and so CI) runs it after the normal suite unless
# SCADAS_SANITIZE=0. Measured from a fresh build-asan/: 1,754 s of CPU for
# build and suite (2,522 s at -O2 -g), the suite about 4 min (README).
set -euo pipefail
cd "$(dirname "$0")/.."
SAN="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
# -O1 -g1: line tables for the reports without full debug info, which is
# most of the instrumented build's time (Beast, nlohmann, faiss headers).
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSCADAS_WERROR=OFF \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DCMAKE_CXX_FLAGS="$SAN" -DCMAKE_EXE_LINKER_FLAGS="$SAN" -DCMAKE_SHARED_LINKER_FLAGS="$SAN" >/dev/null
if [ -n "${SCADAS_SANITIZE_TARGETS:-}" ]; then
  # shellcheck disable=SC2086
  cmake --build build-asan -j2 --target ${SCADAS_SANITIZE_TARGETS}
else
  cmake --build build-asan -j2
fi
# Leak reports from system libraries' process-lifetime allocations are
# suppressed in scripts/lsan.supp (none of scadas' own code is listed there).
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$(pwd)/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# OpenCV dlopens an OpenCL runtime on first use; that library's dynamic TLS
# hands LeakSanitizer's exit-time tracer a bogus range ("DTLS 21 at
# 0x23ed-0x4000034ef", then "Tracer caught signal 11"). scadas runs no OpenCL
# (no GPU), so the instrumented runs go without it.
export OPENCV_OPENCL_RUNTIME=disabled
# The checks of the source tree (label "source": format, layers, the module
# graph) ran in the plain suite; an instrumented build changes nothing in them.
ctest --test-dir build-asan --output-on-failure -j2 --timeout 1200 -LE source "$@"
