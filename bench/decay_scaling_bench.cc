// How a decay fit scales with the number of samples: time per fit (Google Benchmark, with its
// fitted complexity) and the process's peak resident memory after each size. Sizes run in
// increasing order, so the peak after a size is that size's peak.
//   build/decay_scaling_bench --benchmark_counters_tabular=true
#include <sys/resource.h>

#include <benchmark/benchmark.h>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/synth.h"
#include "fitbench/models/registry.h"

namespace {

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux reports kB
}

// Resident memory of the process before any benchmark (libraries, runtime).
const double kBaselineRssMb = peak_rss_mb();

void BM_DecayFit(benchmark::State& state) {
  const auto& model = *fitbench::models::Registry::instance().find("decay");
  fitbench::core::SynthOptions options;
  options.points = static_cast<std::size_t>(state.range(0));
  options.noise_sigma = 5e-6;
  options.seed = 1;
  fitbench::core::Dataset ds;
  ds.data = fitbench::core::synthesize_observations(model, options);
  ds.output_sigma = options.noise_sigma;
  ds.card.path = ds.card.data_path = "(memory)";
  for (auto _ : state) {
    fitbench::core::Dataset copy = ds;
    const auto table = fitbench::core::make_parameter_table(model, copy);
    const auto result = fitbench::core::fit(model, copy, table);
    if (!result.converged()) state.SkipWithError("fit did not converge");
    benchmark::DoNotOptimize(result.metrics.rmse);
  }
  state.SetComplexityN(state.range(0));
  state.counters["peak_rss_MB"] = peak_rss_mb();
  state.counters["above_baseline_MB"] = peak_rss_mb() - kBaselineRssMb;
}

BENCHMARK(BM_DecayFit)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

}  // namespace

BENCHMARK_MAIN();
