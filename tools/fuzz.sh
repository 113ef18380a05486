#!/bin/sh
# Fuzzes fitbench's readers: builds the libFuzzer targets of tests/fuzz (clang, AddressSanitizer and
# UndefinedBehaviorSanitizer; the readers' sources only) in build-fuzz/, then runs each target, as
# many side by side as there are cores,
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
# The targets run side by side, as many at a time as there are cores (each libFuzzer process is one
# thread), so every target gets the same time or runs as alone, in a fraction of the wall time.
fuzz_one() {  # fuzz_one TARGET: runs it, writes build-fuzz/TARGET.result (executions seconds result)
  target="$1"
  log="build-fuzz/$target.log"
  start=$(date +%s)
  if ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "build-fuzz/${target}_fuzz" "$limit" -seed="${FUZZ_SEED:-1}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$findings/${target}-" "$corpus/$target" >"$log" 2>&1; then
    result="no finding"
  else
    result="FINDING (see $log and $findings/)"
  fi
  executions=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  printf '%-10s %12s %10s  %s\n' "$target" "${executions:-?}" "$(($(date +%s) - start))" "$result" \
    >"build-fuzz/$target.result"
}
targets="csv card nist fit_json"
cores="$(nproc)"
pids=""
running=0
for target in $targets; do
  fuzz_one "$target" &
  pids="$pids $!"
  running=$((running + 1))
  if [ "$running" -ge "$cores" ]; then
    for pid in $pids; do wait "$pid"; done
    pids=""
    running=0
  fi
done
for pid in $pids; do wait "$pid"; done
status=0
printf '%-10s %12s %10s  %s\n' target executions seconds result
for target in $targets; do
  cat "build-fuzz/$target.result"
  grep -q "no finding" "build-fuzz/$target.result" || status=1
done
exit "$status"
