#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) into build-fuzz/ and
# runs each for SCADAS_FUZZ_SECONDS (default 60) from its committed seed
# corpus. Inputs found are kept in build-fuzz/corpus/<target>/; a crash is
# saved as build-fuzz/crashes/<target>/crash-* and fails the run: copy it to
# tests/fuzz/regressions/<target>/ once fixed so ctest replays it.
#   bash scripts/fuzz.sh                 build + run every target
#   bash scripts/fuzz.sh fuzz_replay     one target
#   SCADAS_FUZZ_SECONDS=10 bash scripts/fuzz.sh
#   SCADAS_FUZZ_SEED=0 bash scripts/fuzz.sh   a random seed (exploration)
# The seed is fixed (1) by default so that the CI run is reproducible: from
# the committed corpora a clean clone explores the same inputs in the same
# order, and a crash CI reports is found again by the same command. Longer
# exploratory runs use SCADAS_FUZZ_SEED=0 and feed their finds back
# (merged into tests/fuzz/corpus/, crashes into tests/fuzz/regressions/).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH="${SCADAS_FUZZ_SECONDS:-60}"
SEED="${SCADAS_FUZZ_SEED:-1}"
TARGETS=(fuzz_utterance fuzz_function_call fuzz_scene_facts fuzz_bridge_message fuzz_replay
  fuzz_traci_reply fuzz_wav)
[ $# -gt 0 ] && TARGETS=("$@")

SAN="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B build-fuzz -DSCADAS_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS="$SAN -fsanitize=fuzzer-no-link" \
  -DCMAKE_EXE_LINKER_FLAGS="$SAN" >/dev/null
cmake --build build-fuzz -j2 --target "${TARGETS[@]}"

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
failed=()
for t in "${TARGETS[@]}"; do
  work="build-fuzz/corpus/$t"
  crashes="build-fuzz/crashes/$t"
  mkdir -p "$work" "$crashes"
  log="build-fuzz/$t.log"
  echo "fuzz: $t for ${SECONDS_EACH}s (seed $SEED)"
  if ./build-fuzz/tests/fuzz/"$t" "$work" "tests/fuzz/corpus/$t" \
       -max_total_time="$SECONDS_EACH" -seed="$SEED" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix="$crashes/" -print_final_stats=1 >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo 0)
    ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo 0)
    echo "fuzz: $t ok: $runs runs ($((runs / SECONDS_EACH))/s), cov $cov edges, ft $ft, corpus $(ls "$work" | wc -l) files"
  else
    echo "fuzz: $t FAILED, see $log and $crashes/"
    tail -40 "$log"
    failed+=("$t")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: crashes in ${failed[*]}"
  exit 1
fi
