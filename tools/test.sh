#!/bin/sh
# Builds and runs the whole test suite twice: an optimised build, then a build instrumented with
# AddressSanitizer and UndefinedBehaviorSanitizer. Installs missing dependencies first.
set -eu
cd "$(dirname "$0")/.."
tools/deps.sh
jobs="$(nproc)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"
# -O1 with line tables (-g1), as the AddressSanitizer documentation advises: it compiles the
# template-heavy tests about 40% faster than RelWithDebInfo's -O2 -g and keeps usable stack traces.
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DFITBENCH_SANITIZE=ON >/dev/null
cmake --build build-sanitize -j"$jobs"
# The statistical tests (100 seeded refines per scenario, names containing "Statistical"; the interval
# coverage of every model over seeds, Coverage.NinetyFivePercent*; the simulated scenarios' fits over
# seeds, SimScenarioFit.*Seeds / *WellAboveTheNoise) run in the optimised build only: they repeat
# code paths the single-dataset tests already run under the sanitizers, and would take most of the
# CI budget there. So does ShippedAmbientForcing (a refine of a 2000-sample record under the
# ambient-forcing likelihood: 25 s optimised, over 15 min instrumented), whose Kalman-filter code
# the ambient unit tests (tests/core/ambient_test.cc) run under the sanitizers. So do the refines of
# the full-length shipped ring-downs (600-2000 samples: 1-4 minutes each instrumented; names below,
# AdversarialRefine among them):
# ShortRecordRefine runs the same paths of the loop (score tests, multistarts, ODE effects, guards,
# noise candidates, optimum restarts, the free-decay check) on 300-sample records under the
# sanitizers, and ShippedForcedStart.FreeDecayFoundWithinOnePeriodOfTheRelease the window adoption.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-sanitize --output-on-failure -j"$jobs" \
  -E 'Statistical|ShippedAmbientForcing|Coverage\.NinetyFivePercent|SimScenarioFit\.(CleanControlIntervalsCoverTheBaseTruthAbout95PercentOfSeeds|EffectDatasetsLeaveTheBaseModelWellAboveTheNoise)|ShippedUndeclaredEffect\..*decay_|ShippedFreeDecay|ShippedOutsideTheLibrary|ShippedColouredNoise|ShippedHardeningSpring|AttributionGuards|ShippedForcedStart\.CardSwitchesTheCheckOff|EffectsUnderTheNoiseModel|AdversarialRefine'
echo "fitbench: all tests passed (optimised and sanitized builds)"
