#!/usr/bin/env bash
# The project's library graph from CMake (--graphviz, a scratch configure):
# which target links which (tests, benchmarks, fuzzers and external libraries
# left out). It writes the graph to docs/modules.dot, draws it into
# docs/modules.png (graphviz's dot: `apt-get install graphviz`) and stamps the
# picture with the graph's hash (docs/modules.png.sha256).
#   bash scripts/module_graph.sh           regenerate the graph and the picture
#   bash scripts/module_graph.sh --check   fail when the committed graph or the
#                                          picture is older than CMake's graph
#                                          (no graphviz needed: the `module_graph` test)
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-}"
dot_file=docs/modules.dot png=docs/modules.png stamp=docs/modules.png.sha256

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/build"
cat > "$tmp/build/CMakeGraphVizOptions.cmake" <<'OPTS'
set(GRAPHVIZ_EXTERNAL_LIBS OFF)
set(GRAPHVIZ_GENERATE_PER_TARGET OFF)
set(GRAPHVIZ_GENERATE_DEPENDERS OFF)
set(GRAPHVIZ_IGNORE_TARGETS "_test$;_bench$;^fuzz_;_corpus$;scadas_warnings;scadas_test_")
OPTS
cmake -S . -B "$tmp/build" -DSCADAS_BUILD_TESTS=OFF --graphviz="$tmp/modules.dot" >/dev/null
# Drop CMake's legend cluster: the picture is the modules only.
sed '/subgraph clusterLegend/,/^}/d' "$tmp/modules.dot" > "$tmp/clean.dot"

if [ "$mode" = --check ]; then
  bad=0
  if ! diff -u "$dot_file" "$tmp/clean.dot" >&2; then
    echo "module_graph: $dot_file is older than CMake's graph (above); regenerate: bash scripts/module_graph.sh" >&2
    bad=1
  fi
  if [ "$(sha256sum < "$dot_file" | cut -d' ' -f1)" != "$(cat "$stamp" 2>/dev/null)" ]; then
    echo "module_graph: $png was not drawn from $dot_file ($stamp differs); regenerate: bash scripts/module_graph.sh" >&2
    bad=1
  fi
  [ "$bad" = 0 ] && echo "module_graph: $png shows CMake's current graph"
  exit "$bad"
fi

command -v dot >/dev/null || { echo "module_graph: needs graphviz's dot (apt-get install graphviz)" >&2; exit 2; }
cp "$tmp/clean.dot" "$dot_file"
dot -Tpng -Grankdir=BT -Gdpi=110 "$dot_file" -o "$png"
sha256sum < "$dot_file" | cut -d' ' -f1 > "$stamp"
echo "module_graph: wrote $dot_file, $png and $stamp"
