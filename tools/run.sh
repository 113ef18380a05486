#!/bin/sh
# The main job: install dependencies, build fitbench (Release), fit every dataset under datasets/
# and write the parameter sets and reports to fits/, printing a summary table; fit 000's Bode
# experiments jointly and predict the tails' swimming speed from their fits; then regenerate the
# papers' published numbers (fits/tables/).
set -eu
cd "$(dirname "$0")/.."
tools/deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target fitbench
build/fitbench run datasets -o fits
# 000's Bode experiments fitted together: kappa_e, alpha0, r2 shared by the IPMC alone and the four
# hybrid tails, Gamma2 per tail (a beam-alone sweep cannot separate kappa_e from alpha0 and r2).
build/fitbench fit --joint datasets/ipmc_000_alone.csv datasets/ipmc_000_tail1.csv datasets/ipmc_000_tail2.csv \
  datasets/ipmc_000_tail3.csv datasets/ipmc_000_tail4.csv -o fits/ipmc_000_joint.json > fits/ipmc_000_joint.txt
echo "fitbench fit --joint: 000's beam and four tails -> fits/ipmc_000_joint.json"
# The fitted tails' swimming speed under 000's square wave (3.3 V) with 000 Table I's body drag, next to
# the speeds in datasets/speed_000_tail<N>.csv (synthetic; sim/speed_datasets.h).
mkdir -p fits/speed
for n in 1 2 3 4; do
  build/fitbench predict fits/ipmc_000_tail$n.json --quantity speed --wave square --amplitude 3.3 \
    --C_D 0.12 --S "218 cm^2" --rho 1000 --range 0.1 2.5 --points 241 --sigma -o fits/speed/speed_000_tail$n.predicted.csv
  if command -v gnuplot >/dev/null 2>&1; then
    gnuplot -e "predicted='fits/speed/speed_000_tail$n.predicted.csv'; measured='datasets/speed_000_tail$n.csv'; kind='synthetic'; \
      sigma_mm_s=0.5; label='tail $n'; out='fits/speed/speed_000_tail$n.svg'" tools/plot_speed.gp
  fi
done
echo "fitbench predict: speed (with its sigma) of tails 1-4 under a 3.3 V square wave -> fits/speed/ (against the synthetic speeds of datasets/speed_000_tail*.csv)"
# The papers' published numbers against their regeneration (TABLES.md).
mkdir -p fits/tables
build/fitbench tables > fits/tables/tables.txt
build/fitbench tables -o fits/tables/tables.json >/dev/null
echo "fitbench tables: $(tail -n 1 fits/tables/tables.txt) (fits/tables/, TABLES.md)"
