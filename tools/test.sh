#!/bin/sh
# Builds and runs the whole test suite twice: an optimised build, then a build instrumented with
# AddressSanitizer and UndefinedBehaviorSanitizer; then checks that tools/run.sh writes the same bytes
# twice and fuzzes the readers for a minute each. Installs missing dependencies first. Prints the
# time each stage ended at, counted from the start.
set -eu
cd "$(dirname "$0")/.."
start=$(date +%s)
stage() { echo "fitbench: $1 at $(($(date +%s) - start)) s"; }
tools/deps.sh
jobs="$(nproc)"

# Stage 1, optimised: every test, one process per test (CTest), so that the long statistical tests
# spread over the cores.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$jobs"
stage "optimised build done"
ctest --test-dir build --output-on-failure -j"$jobs"
stage "optimised tests passed"

# The batch split over a real Slurm job array: a one-node cluster started here (munged, slurmctld,
# slurmd; tools/slurm_test.sh installs slurm-wlm and munge, needs root, and stops every daemon it
# started), `sbatch --wait --array=0-2` of examples/slurm/fitbench_array.sbatch, `fitbench merge`,
# and the merge compared byte for byte with one unsharded `fitbench run`.
if [ "$(id -u)" -eq 0 ]; then
  tools/slurm_test.sh build/fitbench datasets build/slurm-test
  stage "Slurm array test passed"
else
  echo "fitbench: SKIPPED the Slurm array test: its daemons need root (run tools/slurm_test.sh as root)"
fi

# Stage 2, instrumented: -O1 with line tables (-g1), as the AddressSanitizer documentation advises,
# and without -DNDEBUG: the stage where fitbench's assert()s (its invariants) are compiled in and run.
# Only the CLI and the test binary are built (no benchmarks).
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DFITBENCH_SANITIZE=ON >/dev/null
cmake --build build-sanitize -j"$jobs" --target fitbench fitbench_tests
stage "instrumented build done"

# What the instrumented stage leaves to the optimised one (a GoogleTest negative filter):
#  - the statistical tests: 100 seeded refines per scenario (names containing "Statistical"), the
#    interval coverage of every model over seeds (Coverage.NinetyFivePercent*), the simulated
#    scenarios' fits over seeds (two SimScenarioFit tests). They repeat code paths the single-dataset
#    tests run under the sanitizers, and would take most of the CI budget there;
#  - ShippedAmbientForcing, a refine of a 2000-sample record under the ambient-forcing likelihood (25 s
#    optimised, over 15 min instrumented), whose Kalman-filter code tests/core/ambient_test.cc runs;
#  - the refines of the full-length shipped ring-downs (600-2000 samples, 1-4 minutes each
#    instrumented). ShortRecordRefine runs the same paths of the loop (score tests, multistarts, ODE
#    effects, guards, noise candidates, optimum restarts, the free-decay check) on 300-sample records
#    here, and ShippedForcedStart.FreeDecayFoundWithinOnePeriodOfTheRelease the window adoption.
slow='*Statistical*:*ShippedAmbientForcing*:*Coverage.NinetyFivePercent*'
slow="$slow:SimScenarioFit.CleanControlIntervalsCoverTheBaseTruthAbout95PercentOfSeeds"
slow="$slow:SimScenarioFit.EffectDatasetsLeaveTheBaseModelWellAboveTheNoise"
slow="$slow:*ShippedUndeclaredEffect.*/decay_*:ShippedFreeDecay.*:ShippedOutsideTheLibrary.*:ShippedColouredNoise.*"
slow="$slow:ShippedHardeningSpring.*:AttributionGuards.*:ShippedForcedStart.CardSwitchesTheCheckOff"
slow="$slow:EffectsUnderTheNoiseModel.*:*AdversarialRefine.*"

# The tests run in one process per core (GoogleTest's sharding: test k goes to shard k mod jobs), not
# one process per test: an instrumented process takes about 0.25 s to start, which over a thousand
# tests was a quarter of the stage.
logs="build-sanitize/test-logs"
rm -rf "$logs"
mkdir -p "$logs"
pids=""
shard=0
while [ "$shard" -lt "$jobs" ]; do
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    GTEST_TOTAL_SHARDS="$jobs" GTEST_SHARD_INDEX="$shard" \
    build-sanitize/fitbench_tests --gtest_filter="-$slow" --gtest_brief=1 >"$logs/shard-$shard.log" 2>&1 &
  pids="$pids $!"
  shard=$((shard + 1))
done
failed=0
shard=0
for pid in $pids; do
  if ! wait "$pid"; then failed=1; fi
  echo "--- instrumented shard $shard of $jobs ($logs/shard-$shard.log):"
  cat "$logs/shard-$shard.log"
  shard=$((shard + 1))
done
if [ "$failed" -ne 0 ]; then
  echo "fitbench: instrumented tests FAILED (see the shard logs above)" >&2
  exit 1
fi
stage "instrumented tests passed"

# Stage 3: the same input gives the same bytes out (tools/run.sh twice), and a short fuzz of the
# readers (a minute per target; tools/fuzz.sh with FUZZ_RUNS=1000000 for the long run).
tools/determinism.sh
stage "determinism check passed"
tools/fuzz.sh "${FUZZ_SECONDS:-60}"
stage "fuzzing found nothing"
echo "fitbench: all tests passed (optimised and sanitized builds, determinism, fuzzing)"
