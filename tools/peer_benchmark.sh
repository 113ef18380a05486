#!/bin/sh
# Installs the peers from Debian (python3-scipy, python3-lmfit), builds fitbench (Release) and runs
# tools/peer_benchmark.py, refreshing its tables in BENCHMARKS.md. Arguments go to the script.
set -eu
cd "$(dirname "$0")/.."
tools/deps.sh
for p in python3-scipy python3-lmfit; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || {
    SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    $SUDO apt-get update && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y python3-scipy python3-lmfit
    break
  }
done
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target fitbench
OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 /usr/bin/python3 tools/peer_benchmark.py --fitbench build/fitbench --markdown BENCHMARKS.md "$@"
