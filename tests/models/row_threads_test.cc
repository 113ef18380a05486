#include "fitbench/models/row_threads.h"

#include <atomic>
#include <cstring>
#include <memory>
#include <vector>

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include "fitbench/core/fit.h"
#include "fitbench/core/parameter_table.h"
#include "../support/example_data.h"

namespace fitbench::models {
namespace {

// Restores the process's thread count when a test ends.
class RowThreads : public ::testing::Test {
 protected:
  void TearDown() override { set_row_threads(saved_); }
  int saved_ = row_threads();
};

TEST_F(RowThreads, ChunksCoverEveryRowOnceAndAndTheResults) {
  for (int threads : {1, 2, 3, 7}) {
    set_row_threads(threads);
    for (std::size_t n : {std::size_t{0}, std::size_t{1}, kMinRowsPerThread - 1, 2 * kMinRowsPerThread + 5,
                          7 * kMinRowsPerThread + 3}) {
      std::vector<std::atomic<int>> seen(n);
      std::atomic<int> calls{0};
      EXPECT_TRUE(for_row_chunks(n, [&](std::size_t begin, std::size_t end) {
        ++calls;
        EXPECT_GE(end - begin, n < kMinRowsPerThread ? n : kMinRowsPerThread);
        for (std::size_t i = begin; i < end; ++i) ++seen[i];
        return true;
      }));
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(seen[i].load(), 1) << "row " << i << " of " << n;
      const int expected = static_cast<int>(std::min<std::size_t>(threads, std::max<std::size_t>(1, n / kMinRowsPerThread)));
      EXPECT_EQ(calls.load(), expected) << threads << " threads, " << n << " rows";
      // A chunk that refuses its rows makes the whole evaluation refuse, whichever chunk it is.
      if (n > 0) {
        EXPECT_FALSE(for_row_chunks(n, [&](std::size_t begin, std::size_t end) { return !(begin <= n / 2 && n / 2 < end); }))
            << threads << " threads, " << n << " rows";
      }
    }
  }
}

// The batch block of every registered model, evaluated on one thread and on several: residuals and
// Jacobians identical to the last bit (the rows are independent, nothing is summed across them).
TEST_F(RowThreads, BatchBlocksGiveTheSameBitsOnAnyNumberOfThreads) {
  for (const auto& m : Registry::instance().all()) {
    core::SynthOptions o;
    // two chunks: the least that splits (ipmc's rows are costly); a model with several inputs has its
    // example points, and a row cost that splits them (swimmer: one row per thread)
    if (m.spec.inputs.size() == 1) o.points = 2 * kMinRowsPerThread + 11;
    o.noise_sigma = 0.0;
    o.seed = 5;
    const Observations d = core::synthesize_observations(m, o);
    const std::size_t n = d.size(), P = m.num_parameters();
    std::vector<double> p = m.spec.example.parameters;
    const double* blocks[] = {p.data()};
    std::vector<std::vector<double>> r(2, std::vector<double>(n)), J(2, std::vector<double>(n * P)), r_only(2, std::vector<double>(n));
    for (int pass = 0; pass < 2; ++pass) {
      set_row_threads(pass == 0 ? 1 : 3);
      std::unique_ptr<ceres::CostFunction> cost(m.make_batch_cost(d));
      double* jac[] = {J[pass].data()};
      ASSERT_TRUE(cost->Evaluate(blocks, r[pass].data(), jac)) << m.spec.name;
      ASSERT_TRUE(cost->Evaluate(blocks, r_only[pass].data(), nullptr)) << m.spec.name;
    }
    EXPECT_EQ(0, std::memcmp(r[0].data(), r[1].data(), n * sizeof(double))) << m.spec.name;
    EXPECT_EQ(0, std::memcmp(r_only[0].data(), r_only[1].data(), n * sizeof(double))) << m.spec.name;
    EXPECT_EQ(0, std::memcmp(J[0].data(), J[1].data(), n * P * sizeof(double))) << m.spec.name;
  }
}

// A whole fit on one thread and on two: every reported number identical.
TEST_F(RowThreads, FitOnTwoThreadsEqualsTheFitOnOne) {
  const Model& m = testing_support::model("decay");
  core::SynthOptions o;
  o.points = 2 * kMinRowsPerThread + 7;
  o.noise_sigma = 5e-6;
  o.seed = 11;
  core::Dataset ds;
  ds.data = core::synthesize_observations(m, o);
  ds.output_sigma = o.noise_sigma;
  ds.card.path = ds.card.data_path = "(memory)";
  std::vector<std::string> dumps;
  for (int threads : {1, 2}) {
    set_row_threads(threads);
    const auto table = core::make_parameter_table(m, ds);
    const core::FitResult result = core::fit(m, ds, table);
    ASSERT_TRUE(result.converged()) << result.solver_message;
    dumps.push_back(result.to_json().dump());
  }
  EXPECT_EQ(dumps[0], dumps[1]);
}

}  // namespace
}  // namespace fitbench::models
