#!/usr/bin/env bash
# Installs every Debian package scadas needs (only the missing ones: a second
# run does no apt work at all), then configures and builds build/scadas, the
# one binary every command (demo, sim, serve, chat) runs. The tests are built
# by scripts/test.sh, which needs them; the demo does not.
#   bash scripts/setup.sh            install + configure + build the scadas binary
#   bash scripts/setup.sh --deps     install only
# In CI (CI=true) warnings are errors.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config git
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcurl4-openssl-dev libboost-dev
  libsqlite3-dev libfaiss-dev libblas-dev liblapack-dev libopencv-dev
  sumo sumo-tools libzmq3-dev cppzmq-dev
  postgresql-15 libpq-dev
  chromium fonts-dejavu-core
  gnuplot-nox
  libpocketsphinx-dev pocketsphinx-en-us libespeak-ng-dev espeak-ng-data sox
  clang libclang-rt-14-dev clang-format
)
# The browser test runs node (>= 20 for playwright-core); Debian's nodejs only
# when the machine has no node at all.
command -v node >/dev/null 2>&1 || PACKAGES+=(nodejs npm)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#PACKAGES[@]} Debian packages present"
fi

[ "${1:-}" = "--deps" ] && exit 0

WERROR=OFF
[ "${CI:-}" = "true" ] && WERROR=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSCADAS_WERROR="$WERROR" >/dev/null
cmake --build build -j2 --target scadas
echo "setup: built $(pwd)/build/scadas"
