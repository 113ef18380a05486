#include "fitbench/core/synth.h"

#include <cmath>

#include <gtest/gtest.h>

#include "fitbench/errors.h"
#include "fitbench/models/registry.h"

namespace fitbench::core {
namespace {

const models::Model& drag() { return *models::Registry::instance().find("drag"); }

TEST(NormalSource, IsStandardNormalAndRepeatable) {
  NormalSource a(123), b(123), c(124);
  double sum = 0, sum2 = 0;
  constexpr int kN = 200000;
  bool differs = false;
  for (int i = 0; i < kN; ++i) {
    const double x = a.next();
    EXPECT_EQ(x, b.next());
    differs = differs || x != c.next();
    sum += x;
    sum2 += x * x;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / kN, 0.0, 4.0 / std::sqrt(kN));
  EXPECT_NEAR(sum2 / kN, 1.0, 0.01);
}

TEST(Synth, SameSeedSameBytesAndTheCardRecordsTheTruth) {
  SynthOptions o;
  o.noise_sigma = 1e-4;
  o.seed = 9;
  o.parameters = {{"C_D", 0.2}};
  o.units = {{"F", "mN"}};
  const auto a = synthesize(drag(), o, "d.csv"), b = synthesize(drag(), o, "d.csv");
  EXPECT_EQ(a.csv, b.csv);
  EXPECT_EQ(a.card.dump(), b.card.dump());
  o.seed = 10;
  EXPECT_NE(synthesize(drag(), o, "d.csv").csv, a.csv);
  EXPECT_EQ(a.card["provenance"]["kind"], "synthetic");
  EXPECT_EQ(a.card["provenance"]["seed"], 9);
  EXPECT_EQ(a.card["provenance"]["true_parameters"]["C_D"]["value"], 0.2);
  EXPECT_EQ(a.card["columns"]["F"]["unit"], "mN");
  EXPECT_DOUBLE_EQ(a.card["columns"]["F"]["sigma"].get<double>(), 0.1);  // 1e-4 N in mN
}

TEST(Synth, NoiseFreeValuesAreTheModelInTheFileUnit) {
  SynthOptions o;
  o.points = 2;
  o.input_range = {{0.1, 0.2}};
  o.units = {{"F", "mN"}};
  const auto s = synthesize(drag(), o, "d.csv");
  // F = ½ · 1000 · 0.12 · 0.0218 · U² → 13.08 mN at 0.1 m/s, 52.32 mN at 0.2 m/s.
  EXPECT_NE(s.csv.find("U,F\n0.1,13.08\n0.2,52.32\n"), std::string::npos) << s.csv;
}

TEST(Synth, RejectsUnknownNames) {
  SynthOptions o;
  o.parameters = {{"Cd", 0.2}};
  try {
    synthesize(drag(), o, "d.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "synth: --param Cd: the model drag has no such parameter");
  }
}

}  // namespace
}  // namespace fitbench::core
