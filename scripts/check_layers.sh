#!/usr/bin/env bash
# Fails when the code crosses the module layers (docs/architecture.md, the one
# place the layers are told):
#
#   1 core
#   2 memory, vision, sim, speech, backends/local, backends/openai    (each: core only)
#   3 agent (core + layer 2), fleet (core, memory),
#     model_server (core, backends/local, backends/openai)
#   4 apps: demo, server, eval; cli, the executable, wires them all
#
# 1. Every `#include "..."` in a module's sources and public headers is
#    resolved to the file it lands on, as the compiler would: beside the
#    including file, then under include/, then in a module's source folder.
#    A public header (include/scadas/<module>/) must be the module's own or
#    one it may depend on; a private header (beside a module's sources) must
#    be the module's own. A quoted include that lands nowhere fails too,
#    except the headers the build generates (listed below).
# 2. No module's CMakeLists.txt exports a folder other than include/ (a
#    PUBLIC or INTERFACE include directory): a private folder stays private.
# 3. With --links, CMake's link graph (--graphviz, from a scratch configure)
#    must keep to the same rule, and the third-party libraries to their owners:
#    libcurl to backends/openai, ZeroMQ to sim, OpenCV to memory, vision and
#    sim (the camera renderer draws the simulator's frames), libpq to fleet,
#    pocketsphinx and espeak-ng to speech.
# Tests and fuzzers are outside the rule (they pin any module, white-box).
#   bash scripts/check_layers.sh [--links]
#   bash scripts/check_layers.sh --self-test   the check fails on planted leaks
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-}"

# What each module may include or link, itself included.
declare -A allowed=(
  [core]="core"
  [memory]="core memory"
  [vision]="core vision"
  [sim]="core sim"
  [speech]="core speech"
  [backends/local]="core backends/local"
  [backends/openai]="core backends/openai"
  [agent]="core memory vision sim backends/local backends/openai agent"
  [fleet]="core memory fleet"
  [model_server]="core backends/local backends/openai model_server"
  [demo]="core memory vision sim backends/local backends/openai agent demo"
  [server]="core memory vision sim speech backends/local backends/openai agent server"
  [eval]="core memory vision sim speech backends/local backends/openai agent model_server demo eval"
  [cli]="core memory vision sim speech backends/local backends/openai agent fleet model_server demo server eval cli"
)
# Where each module's sources are (its public headers are include/scadas/<module>/).
declare -A sources=(
  [core]="src/core" [memory]="memory" [vision]="vision" [sim]="sim" [speech]="speech"
  [backends/local]="src/backends/local" [backends/openai]="src/backends/openai"
  [agent]="src/agent" [fleet]="fleet" [model_server]="src/model_server"
  [demo]="src/demo" [server]="src/server" [eval]="src/eval" [cli]="src/cli"
)
# Headers the build writes into its binary folder (a quoted include that lands
# on no file in the tree is an error unless it is one of these).
generated=" web_assets.hpp "

if [ "$mode" = --self-test ]; then
  # Plant one leak at a time in a copy of the tree; the check must fail on each
  # and name it. (The `layers` test checks that the real tree passes.)
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
  mkdir -p "$tmp/src"
  cp -r scripts include "$tmp/"
  for m in "${!sources[@]}"; do
    mkdir -p "$tmp/$(dirname "${sources[$m]}")"
    cp -r "${sources[$m]}" "$tmp/${sources[$m]}"
  done
  fails=0
  plant() {  # plant NAME FILE TEXT EXPECTED: append TEXT to FILE, expect EXPECTED
    local name="$1" file="$2" text="$3" expected="$4" out rc=0
    cp "$tmp/$file" "$tmp/$file.orig"
    printf '%s\n' "$text" >> "$tmp/$file"
    out="$(bash "$tmp/scripts/check_layers.sh" 2>&1)" || rc=$?
    mv "$tmp/$file.orig" "$tmp/$file"
    if [ "$rc" = 0 ] || ! grep -qF -- "$expected" <<<"$out"; then
      echo "check_layers --self-test: not caught: $name (wanted: $expected)" >&2
      echo "$out" | tail -5 >&2
      fails=1
    else
      echo "check_layers --self-test: caught: $name"
    fi
  }
  plant "a relative include of another module's private header" \
    src/cli/main.cpp '#include "../../memory/sqlite_db.hpp"' \
    "cli may not include memory's private header memory/sqlite_db.hpp"
  plant "a private header reached through an exported folder" \
    src/cli/main.cpp '#include "traci_client.hpp"' \
    "cli may not include sim's private header sim/traci_client.hpp"
  plant "a private header of a lower layer in a public header" \
    include/scadas/agent/agent.hpp '#include "refiner_rules.hpp"' \
    "agent may not include backends/local's private header src/backends/local/refiner_rules.hpp"
  plant "a public header of a higher layer" \
    sim/sim_bridge.cpp '#include "scadas/agent/agent.hpp"' \
    "sim may not include agent's header include/scadas/agent/agent.hpp"
  plant "a module that exports its private folder" \
    sim/CMakeLists.txt 'target_include_directories(scadas_sim INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})' \
    "sim/CMakeLists.txt exports a folder other than include/"
  [ "$fails" = 0 ] && echo "check_layers --self-test: every planted leak fails the check"
  exit "$fails"
fi

# owner_of PATH: sets `owner` to the module whose folder holds PATH (relative
# to the root), or "". (Functions set globals: no subshell per include.)
owner_of() {
  local m best_len=0 dir
  owner=""
  for m in "${!sources[@]}"; do
    for dir in "${sources[$m]}" "include/scadas/$m"; do
      if [[ "$1" == "$dir/"* ]] && ((${#dir} > best_len)); then
        owner="$m" best_len=${#dir}
      fi
    done
  done
}
# normalize PATH: sets `target` to PATH with "." and ".." segments folded.
normalize() {
  local IFS=/ part out=()
  for part in $1; do
    case "$part" in
      "" | .) ;;
      ..) ((${#out[@]})) && unset 'out[${#out[@]}-1]' ;;
      *) out+=("$part") ;;
    esac
  done
  target="${out[*]}"
}

bad=0
for module in "${!sources[@]}"; do
  src="${sources[$module]}"
  dirs=("$src")
  [ -d "include/scadas/$module" ] && dirs+=("include/scadas/$module")
  while IFS=: read -r file line text; do
    inc="${text#*\"}" inc="${inc%%\"*}"
    # Where the compiler finds it: beside the file, under include/, then in
    # the module's own folder (its PRIVATE include directory), then anywhere.
    target=""
    for cand in "${file%/*}/$inc" "include/$inc" "$src/$inc"; do
      if [ -f "$cand" ]; then normalize "$cand"; break; fi
    done
    if [ -z "$target" ]; then
      for m in "${!sources[@]}"; do
        if [ -f "${sources[$m]}/$inc" ]; then normalize "${sources[$m]}/$inc"; break; fi
      done
    fi
    if [ -z "$target" ]; then
      [[ "$generated" == *" ${inc##*/} "* ]] && continue
      echo "$file:$line: \"$inc\" lands on no file in the tree ($module)" >&2
      bad=1
      continue
    fi
    owner_of "$target"
    used="$owner"
    if [ -z "$used" ]; then
      echo "$file:$line: $module includes $target, which belongs to no module" >&2
      bad=1
    elif [[ "$target" == include/scadas/* ]]; then
      [[ " ${allowed[$module]} " == *" $used "* ]] && continue
      echo "$file:$line: $module may not include $used's header $target" >&2
      bad=1
    elif [ "$used" != "$module" ]; then
      echo "$file:$line: $module may not include $used's private header $target" >&2
      bad=1
    fi
  done < <(grep -rnE --include='*.cpp' --include='*.hpp' --include='*.h' --include='*.in' \
             '^\s*#\s*include\s*"' "${dirs[@]}" | sed -E 's/:\s*#\s*include\s*/:#include /' || true)
  # A private folder stays private: the only folder a module exports is include/.
  if [ -f "$src/CMakeLists.txt" ]; then
    # Each target_include_directories(...) call on one line; the folders
    # after PUBLIC or INTERFACE are what it exports.
    while read -r call; do
      section=""
      for word in $call; do
        case "$word" in
          PUBLIC | INTERFACE | PRIVATE) section="$word" ;;
          SYSTEM | BEFORE | AFTER | target_include_directories\(*) ;;
          *)
            [ "$section" = PUBLIC ] || [ "$section" = INTERFACE ] || continue
            case "${word%)}" in
              '${PROJECT_SOURCE_DIR}/include') ;;
              '${'*_INCLUDE_DIRS'}') ;;  # a third-party package's headers
              *)
                echo "$src/CMakeLists.txt exports a folder other than include/: ${word%)} ($module)" >&2
                bad=1
                ;;
            esac
            ;;
        esac
      done
    done < <(sed 's/#.*//' "$src/CMakeLists.txt" | tr '\n' ' ' |
               grep -oE 'target_include_directories\([^)]*\)' || true)
  fi
done
# A header outside every module folder has no owner.
for f in include/scadas/*.hpp; do
  [ -e "$f" ] || continue
  echo "$f: a public header belongs in include/scadas/<module>/" >&2
  bad=1
done

if [ "$mode" = --links ]; then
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
      scadas_model_server) echo model_server ;;
      scadas_demo) echo demo ;; scadas_server) echo server ;;
      scadas_eval) echo eval ;; scadas) echo cli ;;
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
