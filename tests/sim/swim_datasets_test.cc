// The simulated swimming experiments (sim/swim_datasets.h, fitbench simulate swim_002_*): the
// generator is deterministic, and the noise in its files is of the stated size.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fitbench/sim/swim_datasets.h"

namespace fitbench::sim {
namespace {


// The same seed gives the same bytes; another seed other noise on the same operating points.
TEST(SwimDatasets, TheGeneratorIsDeterministic) {
  for (const auto& d : swim_datasets()) {
    const SimulatedSwim a = simulate_swim(d, d.seed, d.stem + ".csv", "truth/" + d.stem + ".truth.json");
    const SimulatedSwim b = simulate_swim(d, d.seed, d.stem + ".csv", "truth/" + d.stem + ".truth.json");
    const SimulatedSwim c = simulate_swim(d, d.seed + 1, d.stem + ".csv", "truth/" + d.stem + ".truth.json");
    EXPECT_EQ(a.csv, b.csv) << d.stem;
    EXPECT_EQ(a.card, b.card) << d.stem;
    EXPECT_EQ(a.truth, b.truth) << d.stem;
    EXPECT_NE(a.csv, c.csv) << d.stem;
    EXPECT_EQ(a.truth["responses"], c.truth["responses"]) << d.stem;
  }
}

// The speeds in the files scatter about the truth file's noise-free speeds by the stated noise.
TEST(SwimDatasets, TheSpeedsScatterAboutTheTruthByTheStatedNoise) {
  double chi2 = 0.0;
  std::size_t n = 0;
  for (const auto& d : swim_datasets()) {
    const SimulatedSwim out = simulate_swim(d, d.seed, d.stem + ".csv", "truth/" + d.stem + ".truth.json");
    std::istringstream in(out.csv);
    std::string line;
    std::size_t row = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#' || line.rfind("d_m", 0) == 0) continue;
      std::vector<double> v;
      std::stringstream cells(line);
      for (std::string c; std::getline(cells, c, ',');) v.push_back(std::stod(c));
      const auto& clean = out.truth["responses"].at(row++);
      EXPECT_NEAR(v[0], clean["d"]["value"].get<double>(), 1e-12);
      const double r = (1e-2 * v[3] - clean["U"]["value"].get<double>()) / kSwimSigmaSpeed_m_s;
      chi2 += r * r;
      ++n;
    }
    EXPECT_EQ(row, d.d_m.size()) << d.stem;
  }
  // 66 speeds: chi2 within its central 99.8 % (about 66 ± 3.1 sqrt(132))
  EXPECT_EQ(n, 66u);
  EXPECT_GT(chi2, 66.0 - 3.1 * std::sqrt(132.0));
  EXPECT_LT(chi2, 66.0 + 3.1 * std::sqrt(132.0));
}

}  // namespace
}  // namespace fitbench::sim
