// The swimmer model's cost (models/swimmer.h): one operating point's steady state (value, and value
// with the 15 derivatives), and the batch residual block of 002's 22 operating points with one, two
// or four channels on 1 and 2 threads (points split over threads, models/row_threads.h).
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

// 002's 22 operating points with range(2) channels at each (1: speed; 2: and yaw; 4: and the tethered
// side force and moment, as swim_002_rich): one cost evaluation on range(0) threads, without the
// Jacobian (range(1) = 0), with it (1), or as a Ceres iteration makes them (2: values at a trial
// point, then the Jacobian there). The coefficients alternate between two sets from one iteration
// to the next, so that no evaluation finds the orbits of the one before kept at its points
// (swimmer::PointCache) except within an iteration of kind 2.
void BM_Swimmer22Points(benchmark::State& state) {
  const auto& model = *fitbench::models::Registry::instance().find("swimmer");
  Observations data = constants();
  const int channels = static_cast<int>(state.range(2));
  const int quantities[4] = {1, 2, 4, 5};
  for (int c = 0; c < channels; ++c) {
    for (const double d : {0.07, 0.10}) {
      for (int k = 0; k < 11; ++k) {
        data.variables["d"].push_back(d);
        data.variables["a"].push_back(d == 0.07 ? 0.0401 : 0.0325);
        data.variables["w"].push_back(3.6 + (14.0 - 3.6) * k / 10.0);
        data.variables["quantity"].push_back(quantities[c]);
        data.variables["y"].push_back(0.0);
      }
    }
  }
  const std::unique_ptr<ceres::CostFunction> cost(model.make_batch_cost(data));
  const auto p = Swimmer::spec().example.parameters;
  auto q = p;
  for (double& v : q) v *= 1.01;
  std::vector<double> r(data.size()), J(data.size() * Swimmer::kNumParameters);
  double* jacobians[1] = {J.data()};
  const int before = fitbench::models::row_threads();
  fitbench::models::set_row_threads(static_cast<int>(state.range(0)));
  bool odd = false;
  for (auto _ : state) {
    const double* parameters[1] = {odd ? q.data() : p.data()};
    odd = !odd;
    bool ok = true;
    if (state.range(1) != 1) ok = cost->Evaluate(parameters, r.data(), nullptr);
    if (state.range(1) != 0) ok = ok && cost->Evaluate(parameters, r.data(), jacobians);
    if (!ok) state.SkipWithError("refused");
    benchmark::DoNotOptimize(r.data());
  }
  fitbench::models::set_row_threads(before);
}
BENCHMARK(BM_Swimmer22Points)
    ->ArgsProduct({{1, 2}, {0, 1, 2}, {1, 2, 4}})
    ->ArgNames({"threads", "jacobian", "channels"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
