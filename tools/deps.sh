#!/bin/sh
# Installs fitbench's build and test dependencies from Debian 12 packages (needs root).
# Does nothing when they are all present already. `tools/deps.sh fuzz` adds clang and its libFuzzer
# runtime (tools/fuzz.sh).
set -eu
PACKAGES="cmake g++ make pkg-config libceres-dev libeigen3-dev libnlopt-cxx-dev nlohmann-json3-dev \
libgtest-dev libcli11-dev libudunits2-dev libboost-dev libssl-dev gnuplot-nox \
python3-jsonschema python3-dev python3-numpy python3-pytest pybind11-dev"
if [ "${1:-}" = "fuzz" ]; then PACKAGES="$PACKAGES clang libclang-rt-14-dev"; fi
missing=""
for p in $PACKAGES; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "fitbench: installing$missing" >&2
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends $missing
fi
