// The identifiability analysis (include/fitbench/core/identifiability.h; src/core/identifiability.cc):
// the scaled coordinates, the combinations and their standard errors against the covariance computed
// here independently, the rule and its threshold, the elimination of parameters without a natural
// size and of nuisances, and what a fit makes of it (identified per parameter, no ci95 when not,
// the JSON and the report).
#include "fitbench/core/identifiability.h"

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "fitbench/core/fit.h"
#include "fitbench/errors.h"
#include "fitbench/models/make_model.h"

#include "../support/common.h"
#include "../support/example_data.h"

namespace fitbench::core {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

FreeParameter positive(const std::string& name, double value) { return {name, value, 0.0, kInf, false, false}; }
FreeParameter sign_free(const std::string& name, double value) { return {name, value, -kInf, kInf, false, false}; }

const IdentifiedParameter& entry(const Identifiability& a, const std::string& name) {
  for (const auto& e : a.parameters) {
    if (e.name == name) return e;
  }
  throw std::runtime_error("no entry " + name);
}

// Two independent positive parameters: B = R D is diagonal, so the combinations are the parameters
// themselves with stderr σ̂ / (r_k |θ_k|), and the rule cuts at q σ̂ / (r_k |θ_k|) = 1.
TEST(Identifiability, IndependentParametersAreJudgedByTheirRelativeHalfWidth) {
  const double q = 1.96, sigma = 0.5;
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(2, 2);
  R(0, 0) = 10.0;  // a = 2: relative stderr σ̂ / (10·2) = 0.025, half-width 0.049
  R(1, 1) = 0.1;   // b = 5: relative stderr 0.5 / (0.1·5) = 1, half-width 1.96
  const Identifiability a = analyse_identifiability(R, {positive("a", 2.0), positive("b", 5.0)}, sigma, q);
  ASSERT_EQ(a.scaled, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(a.singular_values.size(), 2u);
  EXPECT_NEAR(a.singular_values[0], 20.0, 1e-12);
  EXPECT_NEAR(a.singular_values[1], 0.5, 1e-12);
  EXPECT_EQ(a.numerical_rank, 2u);
  ASSERT_EQ(a.combinations.size(), 2u);
  EXPECT_NEAR(a.combinations[0].coefficients[0], 1.0, 1e-12);
  EXPECT_NEAR(*a.combinations[0].stderr_value, sigma / 20.0, 1e-15);
  EXPECT_NEAR(a.combinations[0].value, std::log(2.0), 1e-15);
  EXPECT_TRUE(a.combinations[0].identified);
  EXPECT_NEAR(a.combinations[1].coefficients[1], 1.0, 1e-12);
  EXPECT_NEAR(*a.combinations[1].half_width, q * sigma / 0.5, 1e-12);
  EXPECT_FALSE(a.combinations[1].identified);
  EXPECT_TRUE(entry(a, "a").identified);
  EXPECT_EQ(entry(a, "a").scale, "relative");
  EXPECT_EQ(entry(a, "a").size, 2.0);
  EXPECT_FALSE(entry(a, "b").identified);
  EXPECT_EQ(a.not_identified, std::vector<std::string>{"b"});
  EXPECT_EQ(a.identified_combinations(), 1u);
  EXPECT_TRUE(a.has_free_or_weak_directions());
  EXPECT_CONTAINS(a.summary(), "not identified from these data: b (95% half-width 1.96 times its own size)");

  // Just inside the threshold: stderr 1/q of the value.
  R(1, 1) = q * sigma / 5.0 * (1.0 + 1e-9);
  EXPECT_TRUE(entry(analyse_identifiability(R, {positive("a", 2.0), positive("b", 5.0)}, sigma, q), "b").identified);
}

// Correlated parameters of three scales: each marginal half-width is q·stderr/d with the stderr of
// the covariance σ̂² (RᵀR)⁻¹ computed here, and the combinations' standard errors are those of the
// eigen-directions of the scaled covariance.
TEST(Identifiability, MarginalHalfWidthsAreTheCovariancesOverTheSizes) {
  Eigen::MatrixXd R(3, 3);
  R << 4.0, 1.5, -0.7,
       0.0, 0.9, 0.4,
       0.0, 0.0, 0.05;
  const double sigma = 1.3, q = 2.1;
  const std::vector<FreeParameter> free = {positive("k", 0.8), {"phase", 0.4, -kPi, kPi, false, false},
                                           {"neg", -3.0, -kInf, 0.0, false, false}};
  const Identifiability a = analyse_identifiability(R, free, sigma, q);
  const Eigen::MatrixXd C = sigma * sigma * (R.transpose() * R).inverse();
  const double sizes[] = {0.8, kPi, 3.0};
  ASSERT_EQ(a.parameters.size(), 3u);
  EXPECT_EQ(a.parameters[1].scale, "bounds");
  EXPECT_EQ(a.parameters[2].scale, "relative");
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(*a.parameters[static_cast<std::size_t>(k)].half_width, q * std::sqrt(C(k, k)) / sizes[k],
                1e-10 * q * std::sqrt(C(k, k)) / sizes[k]) << k;
  }
  // Scaled covariance D⁻¹ C D⁻¹: its eigenvalues are the combinations' variances.
  Eigen::MatrixXd Cs = C;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) Cs(i, j) /= sizes[i] * sizes[j];
  }
  // Its eigenvalues, ascending, are the variances of the combinations, whose singular values descend.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Cs);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto ie = static_cast<Eigen::Index>(i);
    const double se = std::sqrt(eig.eigenvalues()(ie));
    EXPECT_NEAR(*a.combinations[i].stderr_value, se, 1e-10 * se) << i;
    EXPECT_NEAR(*a.combinations[i].half_width, q * se, 1e-10 * q * se) << i;
    const Eigen::Map<const Eigen::VectorXd> v(a.combinations[i].coefficients.data(), 3);
    EXPECT_NEAR(std::abs(v.dot(eig.eigenvectors().col(ie))), 1.0, 1e-9) << i;
    EXPECT_NEAR(v.norm(), 1.0, 1e-12);
    Eigen::Index largest;
    v.cwiseAbs().maxCoeff(&largest);
    EXPECT_GT(v(largest), 0.0);
    // value: ln|θ| for the relative ones, θ/d for the bounded one.
    EXPECT_NEAR(a.combinations[i].value, v(0) * std::log(0.8) + v(1) * 0.4 / kPi + v(2) * std::log(3.0), 1e-12);
  }
}

// A sign-free offset with no natural size, consistent with zero: identified by the numerical rule,
// and eliminated, so that the slope's half-width is its marginal one (wider than with the offset held).
TEST(Identifiability, AnOffsetConsistentWithZeroIsIdentifiedAndWidensWhatItTradesWith) {
  Eigen::MatrixXd R(2, 2);
  R << 3.0, 2.0,   // slope column, offset column (correlated)
       0.0, 1.0;
  const double sigma = 0.2, q = 1.96;
  const Identifiability a = analyse_identifiability(R, {positive("slope", 1.5), sign_free("offset", 1e-6)}, sigma, q);
  EXPECT_EQ(a.scaled, std::vector<std::string>{"slope"});
  EXPECT_EQ(entry(a, "offset").scale, "none");
  EXPECT_FALSE(entry(a, "offset").half_width.has_value());
  EXPECT_TRUE(entry(a, "offset").identified);  // its stderr is about 0.2, 10⁵ times its value
  const Eigen::MatrixXd C = sigma * sigma * (R.transpose() * R).inverse();
  EXPECT_NEAR(*entry(a, "slope").half_width, q * std::sqrt(C(0, 0)) / 1.5, 1e-12);
  EXPECT_GT(*entry(a, "slope").half_width, q * sigma / (3.0 * 1.5));  // the slope alone: 1/R(0,0)
  // Named by the numerical rule, it is held instead: the slope's half-width is then conditional.
  std::vector<FreeParameter> flagged = {positive("slope", 1.5), sign_free("offset", 1e-6)};
  flagged[1].numerically_unidentifiable = true;
  const Identifiability h = analyse_identifiability(R, flagged, sigma, q);
  EXPECT_EQ(h.held, std::vector<std::string>{"offset"});
  EXPECT_FALSE(entry(h, "offset").identified);
  EXPECT_NEAR(*entry(h, "slope").half_width, q * sigma / (3.0 * 1.5), 1e-12);
}

// A nuisance (a noise coefficient) is eliminated like an offset and not reported.
TEST(Identifiability, NuisancesAreEliminatedAndNotReported) {
  Eigen::MatrixXd R(2, 2);
  R << 2.0, 1.0,
       0.0, 0.5;
  std::vector<FreeParameter> free = {positive("omega", 10.0), {"ar1", 0.3, -1.0, 1.0, false, true}};
  const Identifiability a = analyse_identifiability(R, free, 1.0, 1.96);
  ASSERT_EQ(a.parameters.size(), 1u);
  EXPECT_EQ(a.parameters[0].name, "omega");
  EXPECT_EQ(a.scaled, std::vector<std::string>{"omega"});
  const Eigen::MatrixXd C = (R.transpose() * R).inverse();
  EXPECT_NEAR(*a.parameters[0].half_width, 1.96 * std::sqrt(C(0, 0)) / 10.0, 1e-12);
}

// Only the product of a and b reaches the data: rank 1 of 2, ln a + ln b identified with the value
// ln(ab), the difference free, and neither parameter identified (each dominates the null direction).
TEST(Identifiability, AProductAloneIsACombinationAndItsFactorsAreNot) {
  const double a = 2.0, b = 3.0;
  // Residual rows r = x · a b − y: ∂r/∂a = x b, ∂r/∂b = x a at x = 1, 2.
  Eigen::MatrixXd J(2, 2);
  J << b, a,
       2 * b, 2 * a;
  const Identifiability r = analyse_identifiability(J, {positive("a", a), positive("b", b)}, 0.01, 1.96);
  EXPECT_EQ(r.numerical_rank, 1u);
  ASSERT_EQ(r.combinations.size(), 2u);
  EXPECT_NEAR(r.combinations[0].coefficients[0], std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(r.combinations[0].coefficients[1], std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(r.combinations[0].value, std::sqrt(0.5) * std::log(a * b), 1e-12);
  EXPECT_TRUE(r.combinations[0].identified);
  EXPECT_EQ(r.combinations[0].expression, "0.707 ln(a) + 0.707 ln(b)");
  EXPECT_FALSE(r.combinations[1].stderr_value.has_value());
  EXPECT_FALSE(r.combinations[1].identified);
  EXPECT_FALSE(entry(r, "a").identified);
  EXPECT_FALSE(entry(r, "a").half_width.has_value());
  EXPECT_FALSE(entry(r, "b").identified);
  EXPECT_CONTAINS(r.summary(), "1 combination of the scaled parameters stays free");
  EXPECT_GT(log_det_regularised(r, 1.96 * 1.96), 0.0);
}

// ----------------------------------------------------------------------------------------------
// In a fit: y = A exp(−k x) measured over x in [0, span] with known sigma. Over a short span k
// changes y by little, so its relative half-width exceeds 1; A stays identified.

struct ShortDecay {
  static constexpr int kNumParameters = 2;
  double x, y;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    using std::exp;
    residual[0] = p[0] * exp(-p[1] * x) - y;
    return true;
  }
  static models::ModelSpec spec() {
    return testing_support::xy_spec("short_decay", {{"A", "1", 1.0, 0.0, models::kInf, "amplitude"},
                                                    {"k", "1", 1.0, 0.0, models::kInf, "rate"}});
  }
  static ShortDecay observation(const models::Observations& d, std::size_t i) {
    return {d.variable("x")[i], d.variable("y")[i]};
  }
};

FitResult fit_short_decay(double span, double sigma) {
  static const models::Model m = models::make_model<ShortDecay>();
  std::vector<double> x, y;
  for (int i = 0; i < 20; ++i) {
    x.push_back(span * i / 19.0);
    // Exact data plus a fixed, alternating disturbance of sigma: a deterministic "noise".
    y.push_back(2.0 * std::exp(-1.0 * x.back()) + (i % 2 ? sigma : -sigma));
  }
  return fit(m, testing_support::xy_dataset(x, y, sigma), testing_support::default_table(m));
}

TEST(Identifiability, AFitWritesNoIntervalForAParameterItDoesNotIdentify) {
  const FitResult r = fit_short_decay(0.02, 0.05);
  ASSERT_TRUE(r.converged()) << r.solver_message;
  ASSERT_TRUE(r.covariance_available);
  ASSERT_TRUE(r.identifiability.has_value());
  const auto& A = r.parameters[0];
  const auto& k = r.parameters[1];
  // The rule, against the fit's own numbers: half-width = q · stderr / |value| with q the normal
  // 97.5% quantile (the card gave the sigma).
  const double q = 1.959963984540054;
  EXPECT_NEAR(r.identifiability->quantile, q, 1e-12);
  EXPECT_NEAR(*entry(*r.identifiability, "k").half_width, q * *k.stderr_value / k.parameter.value, 1e-9);
  ASSERT_GT(q * *k.stderr_value / k.parameter.value, 1.0);
  EXPECT_EQ(k.identified, std::optional<bool>(false));
  EXPECT_TRUE(k.stderr_value.has_value());
  EXPECT_FALSE(k.ci95_low.has_value());
  EXPECT_EQ(A.identified, std::optional<bool>(true));
  EXPECT_TRUE(A.ci95_low.has_value());
  const nlohmann::json j = r.to_json();
  EXPECT_TRUE(j["parameters"]["k"]["ci95"].is_null());
  EXPECT_FALSE(j["parameters"]["k"]["stderr"].is_null());
  EXPECT_EQ(j["parameters"]["k"]["identified"], false);
  EXPECT_EQ(j["parameters"]["A"]["identified"], true);
  EXPECT_EQ(j["identifiability"]["not_identified"], nlohmann::json::array({"k"}));
  EXPECT_EQ(j["identifiability"]["threshold"], 1.0);
  const std::string report = r.report();
  EXPECT_CONTAINS(report, "not identified");
  EXPECT_CONTAINS(report, "not identified from these data: k");
  bool warned = false;
  for (const auto& w : r.warnings) warned = warned || testing_support::contains(w, "not identified from these data: k");
  EXPECT_TRUE(warned);
  // Over a long span the same model identifies both, and writes both intervals.
  const FitResult wide = fit_short_decay(3.0, 0.05);
  ASSERT_TRUE(wide.converged());
  EXPECT_EQ(wide.parameters[1].identified, std::optional<bool>(true));
  EXPECT_TRUE(wide.parameters[1].ci95_low.has_value());
  EXPECT_TRUE(wide.identifiability->not_identified.empty());
  // The document reads back byte for byte, the typed block with it.
  const FitResult back = FitResult::from_json(j, "f.json");
  EXPECT_EQ(back.to_json().dump(2), j.dump(2));
  ASSERT_TRUE(back.identifiability.has_value());
  EXPECT_EQ(back.identifiability->not_identified, std::vector<std::string>{"k"});
  EXPECT_EQ(back.parameters[1].identified, std::optional<bool>(false));
}

// Under an AR noise model the coefficients are fitted with the model: the analysis eliminates them,
// so its half-widths are those of the model's reported (marginal) standard errors, and they are not listed.
TEST(Identifiability, NoiseCoefficientsAreNuisancesOfTheFit) {
  const models::Model& m = testing_support::model("decay");
  Dataset ds = testing_support::example_dataset(m, 5e-6, 12, false);
  ds.noise.kind = NoiseKind::kAutoregressive;
  ds.noise.ar = {0.0};
  ds.noise.source = "test";
  const FitResult f = fit(m, ds, make_parameter_table(m, ds));
  ASSERT_TRUE(f.converged()) << f.solver_message;
  ASSERT_TRUE(f.noise.has_value());
  ASSERT_TRUE(f.identifiability.has_value());
  EXPECT_EQ(f.identifiability->scaled, (std::vector<std::string>{"zeta", "omega"}));
  std::vector<std::string> listed;
  for (const auto& e : f.identifiability->parameters) listed.push_back(e.name);
  EXPECT_EQ(listed, (std::vector<std::string>{"x0", "zeta", "omega", "v0", "offset"}));
  for (const std::string name : {"zeta", "omega"}) {
    const auto& p = f.parameters[static_cast<std::size_t>(m.parameter_index(name))];
    EXPECT_NEAR(*entry(*f.identifiability, name).half_width,
                f.identifiability->quantile * *p.stderr_value / p.parameter.value,
                1e-6 * *entry(*f.identifiability, name).half_width) << name;
  }
}

// The reader's message for `j`, or "(no error)".
std::string read_error(const nlohmann::json& j) {
  try {
    (void)FitResult::from_json(j, "f.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Identifiability, TheReaderRefusesABlockThatContradictsItself) {
  nlohmann::json j = fit_short_decay(0.02, 0.05).to_json();
  j["identifiability"]["not_identified"] = nlohmann::json::array();
  EXPECT_CONTAINS(read_error(j), "f.json: identifiability.not_identified: must name exactly the members");
  j = fit_short_decay(0.02, 0.05).to_json();
  j["identifiability"]["scaled"] = {"A", "nope"};
  EXPECT_CONTAINS(read_error(j), "f.json: identifiability.scaled[1]: must name a parameter of the document");
  // A document without the block (written before it existed) reads back without one.
  j = fit_short_decay(0.02, 0.05).to_json();
  j.erase("identifiability");
  for (auto& [name, p] : j["parameters"].items()) p.erase("identified");
  const FitResult old = FitResult::from_json(j, "f.json");
  EXPECT_FALSE(old.identifiability.has_value());
  EXPECT_EQ(old.to_json().dump(2), j.dump(2));
}

}  // namespace
}  // namespace fitbench::core
