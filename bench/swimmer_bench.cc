// The swimmer model's cost (models/swimmer.h): one operating point's steady state (value, and value
// with the 15 derivatives), and the batch residual block of 002's 22 operating points on 1 and 2
// threads (rows split over threads, models/row_threads.h).
//   build/swimmer_bench --benchmark_counters_tabular=true
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>
#include <ceres/cost_function.h>

#include "fitbench/models/registry.h"
#include "fitbench/models/row_threads.h"
#include "fitbench/models/swimmer.h"

namespace {

using fitbench::models::Observations;
using fitbench::models::Swimmer;

Observations constants() {
  Observations data;
  data.constants = Swimmer::example_constants();
  return data;
}

void BM_SwimmerRowValue(benchmark::State& state) {
  Swimmer row;
  row.point = Swimmer::operating_point(constants(), 0.10, 0.0325, 7.0);
  const auto p = Swimmer::spec().example.parameters;
  for (auto _ : state) {
    double r = 0.0;
    if (!row(p.data(), &r)) state.SkipWithError("no steady state");
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_SwimmerRowValue)->Unit(benchmark::kMillisecond);

void BM_SwimmerRowJacobian(benchmark::State& state) {
  Swimmer row;
  row.point = Swimmer::operating_point(constants(), 0.10, 0.0325, 7.0);
  const auto p = Swimmer::spec().example.parameters;
  using Jet = ceres::Jet<double, Swimmer::kNumParameters>;
  Jet pj[Swimmer::kNumParameters];
  for (int k = 0; k < Swimmer::kNumParameters; ++k) pj[k] = Jet(p[k], k);
  for (auto _ : state) {
    Jet r;
    if (!row(pj, &r)) state.SkipWithError("no steady state");
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_SwimmerRowJacobian)->Unit(benchmark::kMillisecond);

// 002's 22 operating points, speed only: one cost evaluation (range 1 = 1: with the Jacobian), on
// range(0) threads.
void BM_Swimmer22Points(benchmark::State& state) {
  const auto& model = *fitbench::models::Registry::instance().find("swimmer");
  Observations data = constants();
  for (const double d : {0.07, 0.10}) {
    for (int k = 0; k < 11; ++k) {
      data.variables["d"].push_back(d);
      data.variables["a"].push_back(d == 0.07 ? 0.0401 : 0.0325);
      data.variables["w"].push_back(3.6 + (14.0 - 3.6) * k / 10.0);
      data.variables["quantity"].push_back(1.0);
      data.variables["y"].push_back(0.0);
    }
  }
  const std::unique_ptr<ceres::CostFunction> cost(model.make_batch_cost(data));
  const auto p = Swimmer::spec().example.parameters;
  const double* parameters[1] = {p.data()};
  std::vector<double> r(data.size()), J(data.size() * Swimmer::kNumParameters);
  double* jacobians[1] = {J.data()};
  const int before = fitbench::models::row_threads();
  fitbench::models::set_row_threads(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    if (!cost->Evaluate(parameters, r.data(), state.range(1) ? jacobians : nullptr)) state.SkipWithError("refused");
    benchmark::DoNotOptimize(r.data());
  }
  fitbench::models::set_row_threads(before);
}
BENCHMARK(BM_Swimmer22Points)->ArgsProduct({{1, 2}, {0, 1}})->ArgNames({"threads", "jacobian"})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
