#!/usr/bin/env bash
# Fails when the code crosses the module layers (docs/architecture.md):
#
#   core -> { memory, vision, sim, speech, backends/local, backends/openai } -> agent
#   core -> memory -> fleet (PostgreSQL replication) -> cli
#        -> apps (demo, server, eval; cli, the executable, wires them all)
#
# 1. Every `#include "scadas/<module>/..."` in a module's sources and public
#    headers must name the module itself or one it may depend on.
# 2. With --links, CMake's link graph (--graphviz, from a scratch configure)
#    must keep to the same rule, and the third-party libraries to their owners:
#    libcurl to backends/openai, ZeroMQ to sim, OpenCV to memory, vision and
#    sim (the camera renderer draws the simulator's frames), libpq to fleet,
#    pocketsphinx and espeak-ng to speech.
# Tests and fuzzers are outside the rule (they pin any module).
#   bash scripts/check_layers.sh [--links]
set -euo pipefail
cd "$(dirname "$0")/.."
links="${1:-}"

# What each module may include or link, itself included.
declare -A allowed=(
  [core]="core"
  [memory]="core memory"
  [fleet]="core memory fleet"
  [vision]="core vision"
  [sim]="core sim"
  [speech]="core speech"
  [backends/local]="core backends/local"
  [backends/openai]="core backends/openai"
  [agent]="core memory vision sim backends/local backends/openai agent"
  [demo]="core memory vision sim backends/local backends/openai agent demo"
  [server]="core memory vision sim speech backends/local backends/openai agent server"
  [eval]="core memory vision sim speech backends/local backends/openai agent demo eval"
  [cli]="core memory vision sim speech backends/local backends/openai agent demo server eval fleet cli"
)
# Where each module's sources are (its public headers are include/scadas/<module>/).
declare -A sources=(
  [core]="src/core" [memory]="memory" [fleet]="fleet" [vision]="vision" [sim]="sim" [speech]="speech"
  [backends/local]="src/backends/local" [backends/openai]="src/backends/openai"
  [agent]="src/agent" [demo]="src/demo" [server]="src/server" [eval]="eval" [cli]="src/cli"
)

bad=0
for module in "${!sources[@]}"; do
  dirs=("${sources[$module]}")
  [ -d "include/scadas/$module" ] && dirs+=("include/scadas/$module")
  while IFS=: read -r file line text; do
    used="$(sed -E 's|.*"scadas/([^"]+)/[^/"]+".*|\1|' <<<"$text")"
    [[ " ${allowed[$module]} " == *" $used "* ]] && continue
    echo "$file:$line: $module may not include scadas/$used ($text)" >&2
    bad=1
  done < <(grep -rnE --include='*.cpp' --include='*.hpp' --include='*.in' \
             '^#include "scadas/' "${dirs[@]}" | grep -v '^tests/' || true)
done
# A header outside every module folder has no owner.
for f in include/scadas/*.hpp; do
  [ -e "$f" ] || continue
  echo "$f: a public header belongs in include/scadas/<module>/" >&2
  bad=1
done

if [ "$links" = --links ]; then
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
  mkdir "$tmp/build"
  cat > "$tmp/build/CMakeGraphVizOptions.cmake" <<'OPTS'
set(GRAPHVIZ_GENERATE_PER_TARGET OFF)
set(GRAPHVIZ_GENERATE_DEPENDERS OFF)
OPTS
  cmake -S . -B "$tmp/build" --graphviz="$tmp/g.dot" >/dev/null
  # node ids -> names, then one "from to" line an edge.
  sed -nE 's/^\s*"(node[0-9]+)" \[ label = "([^"]+)".*/\1 \2/p' "$tmp/g.dot" > "$tmp/nodes"
  sed -nE 's/^\s*"(node[0-9]+)" -> "(node[0-9]+)".*/\1 \2/p' "$tmp/g.dot" > "$tmp/edges"
  declare -A name=()
  while read -r id n; do name[$id]="$n"; done < "$tmp/nodes"
  module_of() {
    case "$1" in
      scadas_core) echo core ;; scadas_memory) echo memory ;; scadas_fleet) echo fleet ;; scadas_vision) echo vision ;;
      scadas_sim) echo sim ;; scadas_speech) echo speech ;; scadas_backend_local) echo backends/local ;;
      scadas_backend_openai) echo backends/openai ;; scadas_agent) echo agent ;;
      scadas_demo) echo demo ;; scadas_server) echo server ;;
      scadas_eval | scadas_test_support) echo eval ;; scadas) echo cli ;;
      *) echo "" ;;
    esac
  }
  while read -r a b; do
    from="${name[$a]}" to="${name[$b]}"
    fm="$(module_of "$from")"
    [ -n "$fm" ] || continue  # tests, fuzzers, interface helpers
    tm="$(module_of "$to")"
    if [ -n "$tm" ]; then
      [[ " ${allowed[$fm]} " == *" $tm "* ]] && continue
      echo "CMake: $from links $to ($fm may not depend on $tm)" >&2
      bad=1
      continue
    fi
    case "$to" in
      *curl*) owners="backends/openai" ;;
      *ZMQ* | *zmq*) owners="sim" ;;
      opencv_*) owners="memory vision sim" ;;
      *LIBPQ* | *libpq*) owners="fleet" ;;
      *POCKETSPHINX* | *pocketsphinx* | *ESPEAK* | *espeak*) owners="speech" ;;
      *) continue ;;
    esac
    [[ " $owners " == *" $fm "* ]] && continue
    echo "CMake: $from links $to (only $owners may)" >&2
    bad=1
  done < "$tmp/edges"
fi

if [ "$bad" = 0 ]; then
  echo "check_layers: every include and link keeps to the layers"
fi
exit "$bad"
