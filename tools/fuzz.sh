#!/bin/sh
# Fuzzes fitbench's readers: builds the libFuzzer targets of tests/fuzz (clang, AddressSanitizer and
# UndefinedBehaviorSanitizer; the readers' sources only) in build-fuzz/, then runs each target
#   tools/fuzz.sh [SECONDS]          for SECONDS seconds each (default 60), or
#   FUZZ_RUNS=N tools/fuzz.sh        for N executions each (e.g. 1000000).
# libFuzzer's random seed is FUZZ_SEED (default 1), so a run can be repeated.
# Seeds: the shipped data files and cards (datasets/), the fit JSONs (fits/), the NIST problems
# (../shared/nist, when present). The corpus grows in build-fuzz/corpus/ (never in the repository).
# A crash, hang (10 s), leak or sanitizer report stops that target, leaves the input that caused it
# in build-fuzz/findings/ and makes the script exit 1. Prints executions and time per target.
set -eu
cd "$(dirname "$0")/.."
seconds="${1:-60}"
runs="${FUZZ_RUNS:-}"
tools/deps.sh fuzz
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DFITBENCH_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" >/dev/null
cmake --build build-fuzz -j"$(nproc)"

corpus=build-fuzz/corpus
findings=build-fuzz/findings
mkdir -p "$findings"
seed() {  # seed TARGET FILES...: copy the seed files into the target's corpus
  target="$1"
  shift
  mkdir -p "$corpus/$target"
  for f in "$@"; do
    [ -f "$f" ] && cp "$f" "$corpus/$target/seed_$(basename "$f")"
  done
  return 0
}
seed csv datasets/*.csv
# Cards: every .json under datasets/ except the truth files.
seed card $(find datasets -name '*.json' ! -name '*.truth.json' | sort)
if [ -d ../shared/nist ]; then
  seed nist ../shared/nist/*.dat
else
  echo "fitbench fuzz: ../shared/nist is absent: the NIST target starts from an empty corpus" >&2
  mkdir -p "$corpus/nist"
fi
seed fit_json fits/ipmc_*.json fits/drag_*.json

if [ -n "$runs" ]; then limit="-runs=$runs"; else limit="-max_total_time=$seconds"; fi
status=0
printf '%-10s %12s %10s  %s\n' target executions seconds result
for target in csv card nist fit_json; do
  log="build-fuzz/$target.log"
  start=$(date +%s)
  if ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "build-fuzz/${target}_fuzz" "$limit" -seed="${FUZZ_SEED:-1}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$findings/${target}-" "$corpus/$target" >"$log" 2>&1; then
    result="no finding"
  else
    result="FINDING (see $log and $findings/)"
    status=1
  fi
  executions=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  printf '%-10s %12s %10s  %s\n' "$target" "${executions:-?}" "$(($(date +%s) - start))" "$result"
done
exit "$status"
