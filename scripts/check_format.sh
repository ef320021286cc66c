#!/usr/bin/env bash
# Fails when a C++ file in the tree does not match the project's .clang-format
# (Google based, 100 columns), as clang-format 14 (Debian 12's) formats it;
# names each file. The `format` CTest test runs it, so CI fails on an
# unformatted file. --fix formats them in place.
#   bash scripts/check_format.sh [--fix]
set -euo pipefail
cd "$(dirname "$0")/.."
fix="${1:-}"

cf=""
for c in clang-format-14 clang-format; do
  command -v "$c" >/dev/null && { cf="$c"; break; }
done
[ -n "$cf" ] || { echo "check_format: needs clang-format (apt-get install clang-format; bash scripts/setup.sh --deps)" >&2; exit 2; }
version="$("$cf" --version | grep -oE 'version [0-9]+' | grep -oE '[0-9]+')"
[ "$version" = 14 ] || echo "check_format: $cf is version $version; the tree is formatted with 14 (Debian 12), other versions may disagree" >&2

# The tracked C++ files (a tree without .git: every C++ file outside build folders).
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files -- '*.cpp' '*.hpp' '*.h' '*.cc')
else
  mapfile -t files < <(find . -path './build*' -prune -o -path '*/node_modules' -prune -o \
                         -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.cc' \) -print |
                       sed 's|^\./||' | sort)
fi

if [ "$fix" = --fix ]; then
  printf '%s\0' "${files[@]}" | xargs -0 "$cf" -i
  echo "check_format: formatted ${#files[@]} files"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  [ -f "$f" ] || continue
  "$cf" --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  printf 'check_format: not formatted: %s\n' "${bad[@]}" >&2
  echo "check_format: ${#bad[@]} of ${#files[@]} files differ from .clang-format; fix with: bash scripts/check_format.sh --fix" >&2
  exit 1
fi
echo "check_format: all ${#files[@]} C++ files match .clang-format"
