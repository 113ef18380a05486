#!/bin/sh
# The main job: install dependencies, build fitbench (Release), fit every dataset under datasets/
# and write the parameter sets and reports to fits/, printing a summary table; then regenerate the
# papers' published numbers (fits/tables/).
set -eu
cd "$(dirname "$0")/.."
tools/deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target fitbench
build/fitbench run datasets -o fits
# The papers' published numbers against their regeneration (TABLES.md).
mkdir -p fits/tables
build/fitbench tables > fits/tables/tables.txt
build/fitbench tables -o fits/tables/tables.json >/dev/null
echo "fitbench tables: $(tail -n 1 fits/tables/tables.txt) (fits/tables/, TABLES.md)"
