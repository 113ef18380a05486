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
# Debian's interpreter: the one python3-numpy, python3-pytest and pybind11-dev are installed for.
python=/usr/bin/python3
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE="$python" >/dev/null
cmake --build build -j"$jobs"
stage "optimised build done"
# CTest starts the tests it knows to be long first, from the costs of its earlier runs; a fresh clone
# has none, and its longest tests (a few of the 1400) then start late and run alone at the end. So a
# build without its own cost data starts from tools/ctest_costs.txt: the tests of 0.5 s or more, with
# their seconds as measured here, two at a time (name, runs, seconds; the order only, nothing is
# skipped or judged).
mkdir -p build/Testing/Temporary
[ -f build/Testing/Temporary/CTestCostData.txt ] || cp tools/ctest_costs.txt build/Testing/Temporary/CTestCostData.txt
ctest --test-dir build --output-on-failure -j"$jobs"
stage "optimised tests passed"

# The installed package as its users see it: cmake --install into a prefix, the examples/ project
# configured against it with find_package(fitbench) and run on a shipped dataset, and the Python
# module imported from the prefix and tested with pytest against the command line's documents.
prefix="$PWD/build/prefix"
rm -rf "$prefix" build/examples
cmake --install build --prefix "$prefix" >/dev/null
cmake -S examples -B build/examples -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build build/examples -j"$jobs"
build/examples/fit_dataset datasets/drag_000_table1.json build/examples/drag_000_table1.json
build/examples/predict_band build/examples/drag_000_table1.json 0.01 0.05
site="$prefix/lib/python$("$python" -c 'import sys; print("%d.%d" % sys.version_info[:2])')/dist-packages"
PYTHONPATH="$site" "$python" -c "import fitbench; print('python3 -c \"import fitbench\": fitbench', fitbench.__version__)"
PYTHONPATH="$site" FITBENCH="$PWD/build/fitbench" "$python" -m pytest -q -p no:cacheprovider python/tests
# The same install as a Debian package (CPack), which must hold the program, the CMake package and the module.
rm -rf build/package
(cd build && cpack -G DEB -B "$PWD/package" >/dev/null)
deb=$(ls build/package/fitbench_*.deb)
dpkg-deb -c "$deb" > build/package/contents.txt
for f in ./usr/local/bin/fitbench ./usr/local/lib/cmake/fitbench/fitbenchConfig.cmake ./usr/local/include/fitbench/version.h; do
  grep -q " $f\$" build/package/contents.txt || { echo "fitbench: $deb lacks $f" >&2; exit 1; }
done
grep -q "dist-packages/fitbench" build/package/contents.txt || { echo "fitbench: $deb lacks the Python module" >&2; exit 1; }
echo "fitbench: $deb ($(du -k "$deb" | cut -f1) kB): the program, headers, libraries, CMake package and Python module"
stage "installed package, examples and Python module passed"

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
  -DFITBENCH_SANITIZE=ON -DFITBENCH_BUILD_PYTHON=OFF >/dev/null
cmake --build build-sanitize -j"$jobs" --target fitbench fitbench_tests
stage "instrumented build done"

# What the instrumented stage leaves to the optimised one (a GoogleTest negative filter):
#  - the statistical tests: 100 seeded refines per scenario (names containing "Statistical"), the
#    interval coverage of every model over seeds (Coverage.NinetyFivePercent*) and of the swimmer's
#    identified combinations (TruthCheckSwimmer), the simulated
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
slow="$slow:EffectsUnderTheNoiseModel.*:*AdversarialRefine.*:TruthCheckSwimmer.*"

# The tests run in 4 x cores processes (GoogleTest's sharding: test k goes to shard k mod shards), at
# most one per core at a time, not one process per test: an instrumented process takes about 0.25 s to
# start, which over a thousand tests was a quarter of the stage. Shards more than cores, because the
# long tests do not fall evenly: with one shard per core one ran 418 s and the other 187 s. Each shard
# also writes its tests' times (shard-K.json).
logs="build-sanitize/test-logs"
rm -rf "$logs"
mkdir -p "$logs"
shards=$((4 * jobs))
failed=0
(
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export GTEST_TOTAL_SHARDS="$shards" FITBENCH_SLOW_FILTER="-$slow" FITBENCH_TEST_LOGS="$logs"
  seq 0 $((shards - 1)) | xargs -P "$jobs" -n 1 sh -c 'GTEST_SHARD_INDEX="$1" build-sanitize/fitbench_tests \
    --gtest_filter="$FITBENCH_SLOW_FILTER" --gtest_brief=1 --gtest_output="json:$FITBENCH_TEST_LOGS/shard-$1.json" \
    >"$FITBENCH_TEST_LOGS/shard-$1.log" 2>&1' shard
) || failed=1
shard=0
while [ "$shard" -lt "$shards" ]; do
  echo "--- instrumented shard $shard of $shards ($logs/shard-$shard.log):"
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
