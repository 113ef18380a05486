#!/bin/sh
# The main job: install dependencies, build fitbench (Release), fit every dataset under datasets/
# and write the parameter sets and reports to fits/, printing a summary table.
set -eu
cd "$(dirname "$0")/.."
tools/deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target fitbench
build/fitbench run datasets -o fits
