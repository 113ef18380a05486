// ipmc / ipmc_fin: the Bode data layout (levels in dB, phases in degrees, per-row weights), the two
// routes to the virtual mass (mu_v, or mu_m with Sader's Γ1), the fin-geometry rule, the residuals
// of one row against the physics, and the derived quantities.
#include "fitbench/models/ipmc.h"

#include <cmath>
#include <memory>

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include "../support/example_data.h"
#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/models/ipmc_fin.h"
#include "fitbench/models/registry.h"
#include "../support/common.h"

namespace fitbench {
namespace {

using testing_support::kPi;
constexpr double kNepersPerDecibel = 0.11512925464970229;  // ln(10)/20, independent of the loader's copy

const std::vector<double>& table_parameters() {
  static const std::vector<double> p = models::Ipmc::spec().example.parameters;
  return p;
}

models::Observations table_observations() {
  models::Observations d;
  d.constants = models::Ipmc::spec().example.constants;
  return d;
}

constexpr const char* kConstants = R"J("constants": {"L": {"value": 23, "unit": "mm"}, "W": {"value": 15, "unit": "mm"},
    "h": {"value": 115, "unit": "um"}, "T": {"value": 300, "unit": "K"}, "C_minus": {"value": 1091, "unit": "mol/m^3"},
    "mu_v": {"value": 0.2, "unit": "kg/m"}})J";

class IpmcCards : public testing_support::ScratchFolderTest {
 protected:
  void write(const std::string& csv, const std::string& card_json) {
    testing_support::write_bytes(dir_ / "b.csv", csv);
    testing_support::write_bytes(dir_ / "b.json", card_json);
  }
  core::Dataset load(const std::string& model = "ipmc") {
    const io::Card card = io::read_card((dir_ / "b.json").string(), (dir_ / "b.csv").string());
    return core::load_dataset(card, testing_support::model(model));
  }
  std::string error() {
    try {
      load();
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
  std::string path(const char* name) const { return (dir_ / name).string(); }
};

TEST_F(IpmcCards, LevelsInDecibelsAndPhasesInDegreesLoadAsSiWithPerRowWeights) {
  write("f,level,ph\n0.1,-3,-10\n1,-9,-40\n",
        std::string(R"J({"model": "ipmc", "columns": {"f": {"column": "f", "unit": "Hz"},
           "mag": {"column": "level", "unit": "dB(mm/V)", "sigma": 0.5}, "phase": {"column": "ph", "unit": "deg", "sigma": 2}},)J") +
            kConstants + "}");
  const core::Dataset ds = load();
  ASSERT_EQ(ds.size(), 4u);
  EXPECT_EQ(ds.data.variable("component"), (std::vector<double>{1, 1, 2, 2}));
  // 20 lg(|H| / 1 mm/V) = −3 dB: |H| = 1e-3 · 10^(−3/20) m/V.
  EXPECT_NEAR(ds.data.variable("H")[0], 1e-3 * std::pow(10.0, -3.0 / 20.0), 1e-18);
  EXPECT_NEAR(ds.data.variable("H")[1], 1e-3 * std::pow(10.0, -9.0 / 20.0), 1e-18);
  EXPECT_NEAR(ds.data.variable("H")[3], -40.0 * kPi / 180.0, 1e-15);
  EXPECT_EQ(ds.data.units.at("H"), "1");
  // A level's sigma is a sigma of ln|H|: 0.5 dB = 0.0576 Np on every magnitude row; the phase's in rad.
  EXPECT_FALSE(ds.output_sigma.has_value());
  ASSERT_EQ(ds.row_sigma.size(), 4u);
  EXPECT_NEAR(ds.row_sigma[0], 0.5 * kNepersPerDecibel, 1e-16);
  EXPECT_NEAR(ds.row_sigma[1], 0.5 * kNepersPerDecibel, 1e-16);
  EXPECT_NEAR(ds.row_sigma[2], 2.0 * kPi / 180.0, 1e-16);
}

TEST_F(IpmcCards, ALinearMagnitudeSigmaWeighsEachRowBySigmaOverTheMagnitude) {
  write("f,m,ph\n0.1,0.5,-0.1\n1,0.25,-0.7\n",
        std::string(R"J({"model": "ipmc", "columns": {"f": {"column": "f", "unit": "Hz"},
           "mag": {"column": "m", "unit": "mm/V", "sigma": 0.01}, "phase": {"column": "ph", "unit": "rad", "sigma": 0.02}},)J") +
            kConstants + "}");
  const core::Dataset ds = load();
  ASSERT_EQ(ds.row_sigma.size(), 4u);
  EXPECT_NEAR(ds.row_sigma[0], 0.01 / 0.5, 1e-15);   // σ_ln|H| = σ/|H|, unit-free
  EXPECT_NEAR(ds.row_sigma[1], 0.01 / 0.25, 1e-15);
  EXPECT_NEAR(ds.row_sigma[3], 0.02, 1e-15);
}

TEST_F(IpmcCards, ANonPositiveMagnitudeIsRefusedWithItsLine) {
  write("f,m,ph\n0.1,0.5,-0.1\n1,0,-0.7\n",
        std::string(R"J({"model": "ipmc", "columns": {"f": {"column": "f", "unit": "Hz"},
           "mag": {"column": "m", "unit": "mm/V"}, "phase": {"column": "ph", "unit": "rad"}},)J") +
            kConstants + "}");
  EXPECT_EQ(error(), path("b.csv") + ":3: column 'm' (mag) is 0: mag is fitted on a logarithmic scale and must be > 0");
}

TEST_F(IpmcCards, WithoutAVirtualMassTheFitSaysWhatToGive) {
  write("f,m,ph\n0.1,0.5,-0.1\n1,0.25,-0.7\n",
        R"J({"model": "ipmc", "columns": {"f": {"column": "f", "unit": "Hz"},
           "mag": {"column": "m", "unit": "mm/V"}, "phase": {"column": "ph", "unit": "rad"}},
           "constants": {"L": {"value": 23, "unit": "mm"}, "W": {"value": 15, "unit": "mm"},
           "h": {"value": 115, "unit": "um"}, "T": {"value": 300, "unit": "K"}, "C_minus": {"value": 1091, "unit": "mol/m^3"}}})J");
  const core::Dataset ds = load();
  const models::Model& m = testing_support::model("ipmc");
  try {
    std::unique_ptr<ceres::CostFunction> cost(m.make_batch_cost(ds.data));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "constants: the virtual mass per length has no source: give mu_v [kg/m], or mu_m [kg/m] with rho [kg/m^3] "
              "and eta [Pa.s] (then mu_v = mu_m + m_d Re Gamma1(omega1))");
  }
}

// Both sources of the virtual mass at once is ambiguous: refused, naming the field, not resolved by a rule.
TEST(Ipmc, BothMuVAndMuMAreRefusedNamingTheField) {
  models::Observations d = table_observations();
  d.constants.insert({{"mu_m", 0.011}, {"rho", 1000.0}, {"eta", 1.0e-3}});
  d.variables = {{"f", {1.0}}, {"component", {1.0}}, {"H", {1.0}}};
  try {
    models::Ipmc::observation(d, 0);
    FAIL() << "mu_v and mu_m both given, yet no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "constants.mu_m: both mu_v and mu_m are given: give the virtual mass per length mu_v [kg/m] directly, or "
              "the beam's own mass mu_m [kg/m] with rho and eta, not both (fitbench synth: its example gives mu_v; "
              "pass mu_v instead)");
  }
}

// A row of `model` at f with the given constants; its residual with observed |H| = 1 m/V is ln|H|.
template <typename M>
double log_magnitude(const models::Observations& constants, const std::vector<double>& p, double f_hz) {
  models::Observations d = constants;
  d.variables = {{"f", {f_hz}}, {"component", {1.0}}, {"H", {1.0}}};
  const M row = M::observation(d, 0);
  double r = 0.0;
  EXPECT_TRUE(row(p.data(), &r));
  return r;
}

TEST(Ipmc, ResidualsAreLogMagnitudeAndWrappedPhaseOfThePhysics) {
  const models::Observations c = table_observations();
  const auto& p = table_parameters();
  // The physics called directly, with the parameters mapped by hand from the spec's order.
  const models::ipmc::Electrical<double> el{p[0], p[1], p[4], p[2], p[5], p[3], 300.0, 1091.0};
  const models::ipmc::BeamGeometry geom{0.023, 0.015, 115e-6};
  const models::ipmc::FirstMode<double> mode{p[6], p[7], 0.2};
  const double f = 2.5;
  const auto H = models::ipmc::ipmc_tip_response(el, geom, mode, 2 * kPi * f).w_per_V;
  const double magnitude = std::hypot(H.re, H.im), phase = std::atan2(H.im, H.re);

  models::Observations d = c;
  d.variables = {{"f", {f, f}}, {"component", {1.0, 2.0}}, {"H", {2e-4, phase + 6 * kPi + 0.1}}};
  const models::Model& m = testing_support::model("ipmc");
  std::unique_ptr<ceres::CostFunction> cost(m.make_batch_cost(d));
  double r[2];
  const double* blocks[] = {p.data()};
  ASSERT_TRUE(cost->Evaluate(blocks, r, nullptr));
  EXPECT_NEAR(r[0], std::log(magnitude / 2e-4), 1e-12);
  EXPECT_NEAR(r[1], -0.1, 1e-12);  // three turns off: the difference is wrapped
  EXPECT_NEAR(m.predict(d, 0, p), magnitude, 1e-15);  // observation · e^{residual}
}

TEST(Ipmc, TheBeamMassAndSadersGammaGiveTheSameMassAsMuV) {
  namespace hydro = models::hydrodynamics;
  const auto& p = table_parameters();
  const double W = 0.015, rho = 1000.0, eta = 1.0e-3;
  const double m_d = rho * kPi * W * W / 4;
  const double gamma_re = hydro::hydrodynamic_function_rectangular(hydro::beam_reynolds_number(W, 54.0, rho, eta)).real();
  models::Observations via_mu_v = table_observations();
  models::Observations via_gamma = via_mu_v;
  via_gamma.constants.erase("mu_v");
  via_gamma.constants.insert({{"mu_m", 0.2 - m_d * gamma_re}, {"rho", rho}, {"eta", eta}});
  for (double f : {0.05, 1.0, 8.0}) {
    EXPECT_NEAR(log_magnitude<models::Ipmc>(via_gamma, p, f), log_magnitude<models::Ipmc>(via_mu_v, p, f), 1e-12) << f;
  }
  // At another ω1 the fluid's added mass follows Γ1(ω1): μ_v = μ_m + m_d Re Γ1(80 rad/s), and H ∝ 1/μ_v.
  std::vector<double> q = p;
  q[6] = 80.0;
  const double gamma80 = hydro::hydrodynamic_function_rectangular(hydro::beam_reynolds_number(W, 80.0, rho, eta)).real();
  const double mu_v80 = 0.2 - m_d * gamma_re + m_d * gamma80;
  EXPECT_GT(gamma_re, gamma80);  // Re Γ falls with frequency
  EXPECT_NEAR(log_magnitude<models::Ipmc>(via_gamma, q, 1.0) - log_magnitude<models::Ipmc>(via_mu_v, q, 1.0),
              std::log(0.2 / mu_v80), 1e-12);
  // And its Jacobian through Γ1(ω1) (a central difference inside the Jet overload) matches finite differences.
  models::Observations d = via_gamma;
  d.variables = {{"f", {3.0}}, {"component", {1.0}}, {"H", {1e-4}}};
  const models::Model& m = testing_support::model("ipmc");
  std::unique_ptr<ceres::CostFunction> cost(m.make_cost(d, 0));
  std::vector<double> J(q.size());
  double r = 0.0;
  const double* blocks[] = {q.data()};
  double* jac[] = {J.data()};
  ASSERT_TRUE(cost->Evaluate(blocks, &r, jac));
  const double h = 1e-4;
  std::vector<double> up = q, down = q;
  up[6] += h;
  down[6] -= h;
  double ru = 0.0, rd = 0.0;
  const double* bu[] = {up.data()};
  const double* bd[] = {down.data()};
  ASSERT_TRUE(cost->Evaluate(bu, &ru, nullptr));
  ASSERT_TRUE(cost->Evaluate(bd, &rd, nullptr));
  EXPECT_NEAR(J[6], (ru - rd) / (2 * h), 1e-7 * std::abs(J[6]));
}

// Outside Sader's range (Re = ρ W² ω1 / 4η > 1e4: ω1 above about 178 rad/s for W = 15 mm in water)
// Γ1 is not defined; a residual there is a failed evaluation (false, a step the solver rejects),
// never an exception thrown through ceres::Solve, for the model and for an effect composed on it,
// with and without Jacobians. Just inside the range it evaluates.
TEST(Ipmc, OutsideSadersRangeTheResidualFailsAndDoesNotThrow) {
  models::Observations d = table_observations();
  d.constants.erase("mu_v");
  d.constants.insert({{"mu_m", 0.011}, {"rho", 1000.0}, {"eta", 1.0e-3}});
  d.variables = {{"f", {1.0, 1.0}}, {"component", {1.0, 2.0}}, {"H", {1e-4, -0.1}}};
  const double omega_limit = 1.0e4 * 4.0 * 1.0e-3 / (1000.0 * 0.015 * 0.015);  // Re = 1e4
  std::vector<const models::Model*> models = {&testing_support::model("ipmc")};
  const std::vector<const models::Effect*> effects = models::Registry::instance().effects_for("ipmc");
  ASSERT_FALSE(effects.empty());
  const models::Model delayed = models::compose(*models.front(), {effects.front()});
  models.push_back(&delayed);
  for (const models::Model* m : models) {
    std::vector<double> p(m->spec.parameters.size());
    for (std::size_t k = 0; k < p.size(); ++k) p[k] = m->spec.parameters[k].default_initial;
    const std::vector<double> table = table_parameters();
    std::copy(table.begin(), table.end(), p.begin());
    std::unique_ptr<ceres::CostFunction> cost(m->make_batch_cost(d));
    double r[2];
    std::vector<double> J(2 * p.size());
    const double* blocks[] = {p.data()};
    double* jac[] = {J.data()};
    for (double omega1 : {0.999 * omega_limit, 1.001 * omega_limit, 1.0e5}) {
      p[6] = omega1;
      const bool inside = omega1 < omega_limit;
      bool ok = !inside;
      EXPECT_NO_THROW(ok = cost->Evaluate(blocks, r, nullptr)) << m->spec.name << " " << omega1;
      EXPECT_EQ(ok, inside) << m->spec.name << " " << omega1;
      EXPECT_NO_THROW(ok = cost->Evaluate(blocks, r, jac)) << m->spec.name << " " << omega1;
      EXPECT_EQ(ok, inside) << m->spec.name << " " << omega1;
    }
  }
}

// A solver's step onto a bound (0) or past it leaves the physics' domain (ipmc_physics.h's
// preconditions): the residual fails (false) and ipmc_physics.h is not called there, for both models
// and for the second mode, which builds its own first mode.
TEST(Ipmc, ParametersOutsideThePhysicsDomainFailTheResidual) {
  const models::Model with_second_mode = models::compose(
      testing_support::model("ipmc"), {models::Registry::instance().find_effect("ipmc", "second_mode")});
  for (const char* name : {"ipmc", "ipmc_fin", "ipmc+second_mode"}) {
    const models::Model& m = std::string(name) == "ipmc+second_mode" ? with_second_mode : testing_support::model(name);
    models::Observations d;
    d.constants = m.spec.example.constants;
    d.variables = {{"f", {1.0}}, {"component", {1.0}}, {"H", {1e-4}}};
    std::unique_ptr<ceres::CostFunction> cost(m.make_batch_cost(d));
    double r = 0.0;
    std::vector<double> J(m.spec.parameters.size());
    double* jac[] = {J.data()};
    std::vector<double> p = m.spec.example.parameters;
    const double* blocks[] = {p.data()};
    ASSERT_TRUE(cost->Evaluate(blocks, &r, jac)) << name;
    for (std::size_t k = 0; k < 8; ++k) {
      std::vector<double> q = m.spec.example.parameters;
      q[k] = k == 7 ? -0.01 : 0.0;  // zeta1 may be 0, not below
      const double* qb[] = {q.data()};
      EXPECT_FALSE(cost->Evaluate(qb, &r, nullptr)) << name << " " << m.spec.parameters[k].name;
      EXPECT_FALSE(cost->Evaluate(qb, &r, jac)) << name << " " << m.spec.parameters[k].name;
    }
  }
}

TEST(IpmcFin, AFinThatDoesNotStartOnTheBeamIsRefused) {
  models::Observations d = table_observations();
  d.constants.insert({{"L0", 0.025}, {"L1", 0.058}, {"b0", 0.02}, {"b1", 0.04}, {"rho", 1000.0}});
  d.variables = {{"f", {1.0}}, {"component", {1.0}}, {"H", {1e-4}}};
  try {
    models::IpmcFin::observation(d, 0);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "constants: fin geometry: need L0 < L (the fin is glued on the beam) and L1 > L0 (got L0 = "
                                     "0.025000 m, L = 0.023000 m, L1 = 0.058000 m)");
  }
}

TEST(Ipmc, DerivedCutoffIsWhereTheMagnitudeIsDownThreeDecibels) {
  const models::Observations c = table_observations();
  const auto& p = table_parameters();
  const auto derived = models::Ipmc::derived(p, c);
  const auto value = [&](const std::string& name) {
    for (const auto& d : derived) {
      if (d.name == name) return d.value;
    }
    ADD_FAILURE() << "no derived " << name;
    return std::nan("");
  };
  const double fc = value("f_cutoff");
  const double dc = value("H1_static");
  EXPECT_NEAR(std::exp(log_magnitude<models::Ipmc>(c, p, fc)) * std::sqrt(2.0) / dc, 1.0, 1e-9);
  EXPECT_GT(std::exp(log_magnitude<models::Ipmc>(c, p, 0.9 * fc)) * std::sqrt(2.0), dc);  // the first crossing
  EXPECT_NEAR(value("alpha0_sqrt_kappa_e"), p[1] * std::sqrt(p[0]), 1e-18);
  EXPECT_NEAR(value("r2_sqrt_kappa_e"), p[2] * std::sqrt(p[0]), 1e-18);
  // The static displacement: |H1| at 1e-4 Hz agrees with the s → 0 physics, φ1(L) f1(0)/ω1², f1(0) real.
  EXPECT_NEAR(std::exp(log_magnitude<models::Ipmc>(c, p, 1e-6)) / dc, 1.0, 1e-6);
}

}  // namespace
}  // namespace fitbench
