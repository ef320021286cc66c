#!/usr/bin/env bash
# Draws the project's library graph from CMake (--graphviz) into
# docs/modules.png: which target links which (tests, benchmarks, fuzzers and external
# libraries left out). Needs graphviz (`apt-get install graphviz`) and a
# configured build/ (bash scripts/setup.sh).
#   bash scripts/module_graph.sh [OUT.png]
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-docs/modules.png}"
command -v dot >/dev/null || { echo "module_graph: needs graphviz's dot (apt-get install graphviz)" >&2; exit 2; }
[ -f build/CMakeCache.txt ] || { echo "module_graph: configure build/ first (bash scripts/setup.sh)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cat > build/CMakeGraphVizOptions.cmake <<'OPTS'
set(GRAPHVIZ_EXTERNAL_LIBS OFF)
set(GRAPHVIZ_GENERATE_PER_TARGET OFF)
set(GRAPHVIZ_GENERATE_DEPENDERS OFF)
set(GRAPHVIZ_IGNORE_TARGETS "_test$;_bench$;^fuzz_;_corpus$;scadas_warnings;scadas_test_support")
OPTS
(cd build && cmake --graphviz="$tmp/modules.dot" . >/dev/null)
# Drop CMake's legend cluster: the picture is the modules only.
sed '/subgraph clusterLegend/,/^}/d' "$tmp/modules.dot" > "$tmp/clean.dot"
dot -Tpng -Grankdir=BT -Gdpi=110 "$tmp/clean.dot" -o "$out"
echo "module_graph: wrote $out"
