#pragma once
// Model `swimmer`: steady swimming of 002's wire-driven multi-link robotic fish — the mean forward
// speed and the head's yaw and sway at an operating point, from the hydrodynamic coefficients of five
// link groups.
//
//     (U, yaw, sway) = steady periodic solution of the planar chain L0…L10 (swimmer_physics.h)
//                      driven by θ(t) = k sin(w t), k = cos ε (d − (√2/2) d)/a     (002 eqs. 9–15, 21, 24–27)
//
// Variables:  d         disc diameter of the amplitude setting          [m]      (input; 002: 0.07, 0.10)
//             a         wire-law lever of that setting                  [m]      (input; 002 Table 2: 0.0401, 0.0325)
//             w         rotary-disc speed (tail angular frequency)      [rad/s]  (input)
//             quantity  which response a row is (1 U, 2 yaw, 3 sway, 4 side_force,
//                       5 tether_moment)                                [1]      (set by the loader)
//             y         the response, measured in the channels (each optional, at least one):
//               U              mean forward speed over a tail cycle, swimming freely        [m/s]
//               yaw            first-harmonic amplitude of the head's heading               [rad]
//               sway           first-harmonic amplitude of the lateral excursion of the head's
//                              centre of mass                                               [m]
//               side_force     first-harmonic amplitude of the tether's lateral force       [N]
//               tether_moment  first-harmonic amplitude of the tether's yaw moment (nose)   [N m]
//             (the tethered channels are a thrust-stand experiment with the head held still: no
//             steady state to solve. Its mean thrust is not a channel: for this gait it is zero,
//             because θ(t) = k sin(wt) is time-reversible and every force on a held body is odd in
//             the velocities — the free swimmer's thrust comes from the head's recoil)
// Parameters (order of the block; group g = 1…5, by default L0, L1–3, L4–6, L7–9, L10 as 002 §4.2):
//   0–4    c_m_g1 … c_m_g5   added-inertia coefficients  [1]   bounds [0.01, 2]   (002 Table 4)
//   5–9    c_d_g1 … c_d_g5   lateral drag coefficients   [1]   bounds [0.1, 5]
//   10–14  c_f_g1 … c_f_g5   axial friction coefficients [1]   bounds [0.001, 1]
//   start: 002 Table 4's λ0. c_f_g2 … c_f_g4 (the skin-covered tail groups) are held at it unless the
//   card frees them ("fixed": false; the shipped 002 cards free all fifteen, as 002 fits them).
// Constants (card `constants`, all required: each is a choice 002 leaves open, recorded in the JSON):
//   rho [kg/m^3] fluid density; epsilon [rad] wire angle ε (002 Table 2: 0.1309);
//   head_mass [kg] (002 Table 3: 5.043, Table 1's 8.25 kg total would need 7.043);
//   tail_inertia_scale [1] multiplies Table 3's I_z of L1–L9 (as printed they imply a radius of
//     gyration of 0.14 m for 31 mm links; 0.01 reads them as 1e-6 kg m²);
//   depth_head, depth_tail_front, depth_tail_rear, depth_fin [m] the section depths (L0; L1 tapering
//     linearly to L9; the fin's span) on which lateral drag and added mass act;
//   width_ratio [1] section width/depth (frontal reference area only);
//   axial_added_mass_ratio [1] axial added mass as a fraction of the lateral one (≥ 0);
//   friction_reference [1] the axial friction's area: 1 both flanks 2 h l, 2 the frontal area π h (width_ratio h)/4;
//   joint_weight_exponent [1] θ over the ten joints ∝ j^e (0: equal, constant curvature; may be < 0);
//   group2_first_link … group5_first_link [1] the first link (1…10, increasing) of groups 2…5;
//   steps_per_period [1] RK4 steps per tail cycle (≥ 16).
// Numerics (swimmer_physics.h, periodic_orbit.h): the steady state is the fixed point of the period
// map of the momentum, solved by Newton to 1e-10 relative; a point where it does not converge is a
// failed evaluation (the residual returns false), never an exception. Derivatives: the parameters'
// Jets go through ONE period integrated from the converged state, and the implicit function theorem
// supplies the state's own dependence: x0' = (I − Φ_x)⁻¹ ∂x(T)/∂p, output' = ∂G/∂p + ∂G/∂x0 · x0'
// (tests/models/swimmer_test.cc holds it to central differences of the whole solve).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <ceres/jet.h>

#include "fitbench/errors.h"
#include "fitbench/models/kinematics.h"
#include "fitbench/models/model.h"
#include "fitbench/models/periodic_orbit.h"
#include "fitbench/models/row_threads.h"
#include "fitbench/models/swimmer_physics.h"

namespace fitbench::models {

namespace swimmer {

// The number of the response a row holds (the loader's `quantity`).
enum Quantity { kSpeed = 1, kYaw = 2, kSway = 3, kSideForce = 4, kTetherMoment = 5 };

// Precision assumed for a proposed measurement (experiment ranking): a video tracker's mean speed
// over a few cycles, and its heading and position of the head.
inline constexpr double kProposedSigmaSpeed_m_s = 0.005;
inline constexpr double kProposedSigmaYaw_rad = 0.01;
inline constexpr double kProposedSigmaSway_m = 0.002;
// and a thrust stand's load cell (a few per cent of the loads at 002's slowest beat)
inline constexpr double kProposedSigmaForce_N = 0.1;
inline constexpr double kProposedSigmaMoment_N_m = 0.05;

// The steady state at double coefficients: the periodic momentum, the outputs, and the derivatives
// the implicit function theorem needs (∂G/∂x0 for the four outputs, (I − Φ_x)⁻¹).
struct SteadyState {
  PeriodicOrbit<3> orbit;
  Outputs<double> outputs{};
  Eigen::Matrix<double, 4, 3> d_outputs_d_x0 = Eigen::Matrix<double, 4, 3>::Zero();
  Eigen::Matrix3d resolvent = Eigen::Matrix3d::Zero();  // (I − Φ_x)⁻¹
};

inline constexpr int kNumCoefficients = 3 * kGroups;
using CoefficientJet = ceres::Jet<double, kNumCoefficients>;  // derivatives in all fifteen coefficients

// What the batch evaluation (Swimmer::evaluate_rows) keeps of the last coefficients it met at an
// operating point: the speed, yaw and sway rows there come from one periodic orbit, the side force
// and moment rows from one tethered period, and a Jacobian evaluation at the coefficients of the
// value evaluation before it reuses that orbit. Each member is a pure function of the coefficients
// and the point, computed the same way whichever row or evaluation asks first: the values do not
// depend on which did.
struct PointCache {
  std::array<double, kNumCoefficients> p{};
  bool valid = false;  // p holds the coefficients of everything below
  bool steady_done = false, steady_ok = false;
  SteadyState steady;
  bool steady_jet_done = false, steady_jet_ok = false;
  CoefficientJet steady_jet[3];  // speed, yaw, sway with their derivatives through the orbit
  bool tether_done = false, tether_jet_done = false;
  TetherLoads<double> tether{};
  TetherLoads<CoefficientJet> tether_jet{};
};

// One operating point with the body: what every row there shares. The cache is guarded by the mutex
// (one thread evaluates a point at a time).
struct OperatingPoint {
  Body body;
  Schedule schedule;
  double d_m = 0.0, a_m = 0.0, w_rad_s = 0.0;  // the setting, which identifies the point among rows
  mutable std::mutex mutex;
  mutable PointCache cache;
};

inline bool steady_state(const OperatingPoint& op, const Coefficients<double>& c, SteadyState& out) {
  using Jet3 = ceres::Jet<double, 3>;
  const Sample& g0 = op.schedule.samples.front();
  double rest[3];
  for (int k = 0; k < 3; ++k) {
    rest[k] = g0.momentum_body(k);
    for (int grp = 0; grp < kGroups; ++grp) rest[k] += c.c_m[grp] * g0.momentum_added[grp](k);
  }
  Outputs<Jet3> last{};
  const auto map = [&](const auto* x0, auto* xT) {
    using S = std::decay_t<decltype(*x0)>;
    if constexpr (std::is_same_v<S, double>) {
      return integrate_period(op.body, op.schedule, c, x0, xT, static_cast<Outputs<double>*>(nullptr));
    } else {
      return integrate_period(op.body, op.schedule, c, x0, xT, &last);
    }
  };
  PeriodicOrbitOptions options;
  options.scale = 0.01 * op.body.total_mass();  // momentum of the body at 1 cm/s [kg m/s]
  out.orbit = solve_periodic_orbit<3>(map, rest, options);
  if (!out.orbit.converged) return false;
  const Jet3* o[4] = {&last.speed, &last.yaw, &last.sway, &last.net_rotation};
  double* v[4] = {&out.outputs.speed, &out.outputs.yaw, &out.outputs.sway, &out.outputs.net_rotation};
  for (int q = 0; q < 4; ++q) {
    *v[q] = o[q]->a;
    for (int k = 0; k < 3; ++k) out.d_outputs_d_x0(q, k) = o[q]->v[k];
  }
  const Eigen::Matrix3d A = Eigen::Matrix3d::Identity() - out.orbit.monodromy;
  out.resolvent = A.inverse();
  return out.resolvent.allFinite();
}

}  // namespace swimmer

struct Swimmer {
  static constexpr int kNumParameters = 3 * swimmer::kGroups;
  // A row costs milliseconds (a periodic orbit): worth a thread each (row_threads.h).
  static constexpr std::size_t kMinRowsPerThread = 1;
  static constexpr int kMinStepsPerPeriod = 16;
  static constexpr int kMaxStepsPerPeriod = 4096;

  std::shared_ptr<const swimmer::OperatingPoint> point;
  int quantity = swimmer::kSpeed;
  double observed = 0.0;

  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    using namespace swimmer;
    if (quantity >= kSideForce) {  // the head held still: no steady state to solve
      const TetherLoads<T> loads = tether_loads(point->body, point->schedule, coefficients_from(p));
      residual[0] = (quantity == kSideForce ? loads.side_force : loads.moment) - observed;
      return true;
    }
    double pd[kNumParameters];
    for (int k = 0; k < kNumParameters; ++k) pd[k] = scalar_value(p[k]);
    SteadyState steady;
    if (!steady_state(*point, coefficients_from(pd), steady)) return false;
    const int q = quantity - 1;
    if constexpr (std::is_same_v<T, double>) {
      const double values[3] = {steady.outputs.speed, steady.outputs.yaw, steady.outputs.sway};
      residual[0] = values[q] - observed;
    } else {
      T out[3];
      if (!orbit_derivatives(*point, steady, p, out)) return false;
      residual[0] = out[q] - observed;
    }
    return true;
  }

  // The batch block's evaluation (make_model.h): rows grouped by operating point (d, a, w), each
  // point's orbit or tethered period computed once for all its rows, and kept for a Jacobian
  // evaluation at the same coefficients (swimmer::PointCache); points split over threads
  // (row_threads.h), one thread per point. Every row's residual and Jacobian row equal operator()'s
  // with doubles and with Jets in the fifteen coefficients. `jacobian`: rows × 15, row-major, or null.
  static bool evaluate_rows(const std::vector<Swimmer>& rows, const double* p, double* residuals, double* jacobian) {
    std::vector<std::vector<std::size_t>> points;  // rows by point, in order of first appearance
    std::map<std::array<double, 3>, std::size_t> index;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const swimmer::OperatingPoint& op = *rows[i].point;
      const auto [it, added] = index.emplace(std::array<double, 3>{op.d_m, op.a_m, op.w_rad_s}, points.size());
      if (added) points.emplace_back();
      points[it->second].push_back(i);
    }
    return for_row_chunks(points.size(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        if (!evaluate_point(rows, points[k], p, residuals, jacobian)) return false;
      }
      return true;
    }, 1);
  }

  static swimmer::SwimmerChoices choices(const Observations& data) {
    swimmer::SwimmerChoices c;
    c.rho_kg_m3 = data.constant("rho");
    c.head_mass_kg = data.constant("head_mass");
    c.tail_inertia_scale = data.constant("tail_inertia_scale");
    c.depth_head_m = data.constant("depth_head");
    c.depth_tail_front_m = data.constant("depth_tail_front");
    c.depth_tail_rear_m = data.constant("depth_tail_rear");
    c.depth_fin_m = data.constant("depth_fin");
    c.width_ratio = data.constant("width_ratio");
    c.axial_added_mass_ratio = data.constant("axial_added_mass_ratio");
    c.friction_reference = static_cast<int>(std::lround(data.constant("friction_reference")));
    c.joint_weight_exponent = data.constant("joint_weight_exponent");
    if (c.friction_reference != 1 && c.friction_reference != 2) {
      throw InputError("constants.friction_reference", "must be 1 (both flanks) or 2 (frontal area), got " +
                                                           std::to_string(data.constant("friction_reference")));
    }
    int previous = 0;
    for (int g = 1; g < swimmer::kGroups; ++g) {
      const std::string name = "group" + std::to_string(g + 1) + "_first_link";
      const double v = data.constant(name);
      c.group_first_link[g] = static_cast<int>(std::lround(v));
      if (v != c.group_first_link[g] || c.group_first_link[g] <= previous || c.group_first_link[g] > swimmer::kJoints) {
        throw InputError("constants." + name, "must be a whole link number above the previous group's first link (" +
                                                  std::to_string(previous) + ") and at most " +
                                                  std::to_string(swimmer::kJoints) + ", got " + std::to_string(v) +
                                                  " (002's groups: 1, 4, 7, 10)");
      }
      previous = c.group_first_link[g];
    }
    const double steps = data.constant("steps_per_period");
    if (steps != std::floor(steps) || steps < kMinStepsPerPeriod || steps > kMaxStepsPerPeriod) {
      throw InputError("constants.steps_per_period", "must be a whole number from " + std::to_string(kMinStepsPerPeriod) +
                                                         " to " + std::to_string(kMaxStepsPerPeriod) + ", got " +
                                                         std::to_string(steps));
    }
    return c;
  }

  static std::shared_ptr<const swimmer::OperatingPoint> operating_point(const Observations& data, double d_m,
                                                                         double a_m, double w_rad_s) {
    auto op = std::make_shared<swimmer::OperatingPoint>();
    op->d_m = d_m;
    op->a_m = a_m;
    op->w_rad_s = w_rad_s;
    op->body = swimmer::make_body(choices(data));
    const int steps = static_cast<int>(std::lround(data.constant("steps_per_period")));
    op->schedule = swimmer::make_schedule(
        op->body, kinematics::wire_tail_amplitude_rad(a_m, data.constant("epsilon"), d_m), w_rad_s, steps);
    return op;
  }

  static Swimmer observation(const Observations& data, std::size_t i) {
    for (const char* name : {"d", "a", "w"}) {
      const double v = data.variable(name)[i];
      if (!(v > 0.0) || !std::isfinite(v)) {
        throw InputError(std::string("row ") + std::to_string(i + 1) + ": " + name,
                         "must be > 0 and finite, got " + std::to_string(v));
      }
    }
    Swimmer s;
    s.point = operating_point(data, data.variable("d")[i], data.variable("a")[i], data.variable("w")[i]);
    s.quantity = static_cast<int>(std::lround(data.variable("quantity")[i]));
    s.observed = data.variable("y")[i];
    return s;
  }

  static ModelSpec spec() {
    ModelSpec s;
    s.name = "swimmer";
    s.title = "Steady swimming of a wire-driven multi-link fish (hydrodynamic coefficients of five link groups)";
    s.equation =
        "(U, yaw, sway) = periodic steady state of the planar 11-link chain, head free, "
        "tail theta = cos(eps)(d - d/sqrt2)/a sin(w t), Kirchhoff added mass, lateral drag, axial friction";
    s.reference = "002 eqs. 9-15, 21, 24-29, Tables 2-4";
    s.inputs = {{"d", "m", "disc diameter of the amplitude setting"},
                {"a", "m", "wire-law lever of the amplitude setting (002 Table 2)"},
                {"w", "rad/s", "rotary-disc speed (tail angular frequency)"}};
    s.output = {"y", "", "swimming response"};
    s.channels = {{"U", "m/s", "mean forward speed over a tail cycle", false, true},
                  {"yaw", "rad", "first-harmonic amplitude of the head's heading", false, true},
                  {"sway", "m", "first-harmonic amplitude of the head's lateral excursion", false, true},
                  {"side_force", "N", "first-harmonic amplitude of the tether's lateral force", false, true},
                  {"tether_moment", "N m", "first-harmonic amplitude of the tether's yaw moment about the nose", false, true}};
    s.channel_variable = "quantity";
    const char* group_links[swimmer::kGroups] = {"L0, the head", "L1-L3", "L4-L6", "L7-L9", "L10, the caudal fin"};
    const double start_m[swimmer::kGroups] = {0.01, 0.07, 0.07, 0.07, 0.06};
    const double start_d[swimmer::kGroups] = {4.0, 1.5, 1.5, 1.5, 2.5};
    for (int g = 0; g < swimmer::kGroups; ++g) {
      s.parameters.push_back({"c_m_g" + std::to_string(g + 1), "1", start_m[g], 0.01, 2.0,
                              std::string("added-inertia coefficient of group ") + std::to_string(g + 1) +
                                  " (default " + group_links[g] + ")"});
    }
    for (int g = 0; g < swimmer::kGroups; ++g) {
      s.parameters.push_back({"c_d_g" + std::to_string(g + 1), "1", start_d[g], 0.1, 5.0,
                              std::string("lateral drag coefficient of group ") + std::to_string(g + 1) +
                                  " (default " + group_links[g] + ")"});
    }
    for (int g = 0; g < swimmer::kGroups; ++g) {
      s.parameters.push_back({"c_f_g" + std::to_string(g + 1), "1", 0.02, 0.001, 1.0,
                              std::string("axial friction coefficient of group ") + std::to_string(g + 1) +
                                  " (default " + group_links[g] + ")"});
      // The skin-covered tail groups' axial friction (9 x 31 mm of flank against the head's 467 mm)
      // is held at 002's start unless the card frees it: no channel of this model separates it from
      // the head's (the three weakest directions of the example's information, README).
      s.parameters.back().fixed = g >= 1 && g <= 3;
    }
    s.constants = {{"rho", "kg/m^3", true, "fluid density"},
                   {"epsilon", "rad", true, "wire angle of the tail law (002 Table 2: 0.1309)"},
                   {"head_mass", "kg", true, "mass of the head L0 (002 Table 3: 5.043)"},
                   {"tail_inertia_scale", "1", true, "factor on 002 Table 3's yaw inertias of L1-L9"},
                   {"depth_head", "m", true, "section depth of the head"},
                   {"depth_tail_front", "m", true, "section depth of L1 (tapering linearly to L9)"},
                   {"depth_tail_rear", "m", true, "section depth of L9"},
                   {"depth_fin", "m", true, "span of the caudal fin L10"},
                   {"width_ratio", "1", true, "section width over depth (frontal reference area)"},
                   {"axial_added_mass_ratio", "1", true, "axial added mass over lateral added mass", false},
                   {"friction_reference", "1", true, "axial friction area: 1 both flanks, 2 frontal area"},
                   {"joint_weight_exponent", "1", true, "tail angle over the joints proportional to j^e (0: equal)", false},
                   {"group2_first_link", "1", true, "first link of group 2 (002: 1)"},
                   {"group3_first_link", "1", true, "first link of group 3 (002: 4)"},
                   {"group4_first_link", "1", true, "first link of group 4 (002: 7)"},
                   {"group5_first_link", "1", true, "first link of group 5 (002: 10)"},
                   {"steps_per_period", "1", true, "RK4 steps per tail cycle"}};
    // A plausible body (the shipped datasets' truth; not 002's Table 4, see datasets/README of swim_002_*).
    s.example.parameters = {1.0, 0.9, 0.9, 0.8, 0.6, 1.5, 1.4, 1.2, 1.3, 2.0, 0.03, 0.02, 0.02, 0.02, 0.04};
    s.example.constants = example_constants();
    s.example.channel_sigma = {swimmer::kProposedSigmaSpeed_m_s, swimmer::kProposedSigmaYaw_rad,
                               swimmer::kProposedSigmaSway_m, swimmer::kProposedSigmaForce_N,
                               swimmer::kProposedSigmaMoment_N_m};
    // Eight amplitude settings (the lever of 002's d1), at frequencies across 002's range: every
    // channel at every point, so that noise-free data determine all fifteen coefficients (the
    // response at one amplitude scales with w alone: quadratic forces and inertia, see README).
    for (int k = 0; k < 8; ++k) {
      s.example.rows["d"].push_back(0.04 + 0.01 * k);
      s.example.rows["a"].push_back(0.0401);
      s.example.rows["w"].push_back(4.0 + 1.4 * k);
    }
    return s;
  }

  // Experiments to propose when the data leave directions free (core/experiment_design.h): every
  // channel at each amplitude setting the data hold, over the data's range of w (six speeds), and speed
  // and yaw at three new settings of d (0.05, 0.085, 0.12 m, with the lever of the nearest setting the
  // data hold). Sigmas: the kProposedSigma* precisions above.
  static std::vector<CandidateExperiment> candidate_experiments(const Observations& data) {
    std::vector<CandidateExperiment> out;
    if (data.size() == 0) return out;
    const auto& d = data.variable("d");
    const auto& a = data.variable("a");
    const auto& w = data.variable("w");
    std::vector<std::pair<double, double>> settings;
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (std::find(settings.begin(), settings.end(), std::pair{d[i], a[i]}) == settings.end()) settings.emplace_back(d[i], a[i]);
    }
    const auto [w_lo, w_hi] = std::minmax_element(w.begin(), w.end());
    const ModelSpec s = spec();
    const auto sweep = [&](int quantity, double dd, double aa, const std::string& where) {
      CandidateExperiment e;
      e.name = s.channels[quantity - 1].name + "_d" + std::to_string(dd).substr(0, 5);
      e.description = s.channels[quantity - 1].description + " at d = " + std::to_string(dd).substr(0, 5) +
                      " m (a = " + std::to_string(aa).substr(0, 6) + " m), six disc speeds " + where;
      e.rows.constants = data.constants;
      e.rows.units = data.units;
      for (int k = 0; k < 6; ++k) {
        e.rows.variables["d"].push_back(dd);
        e.rows.variables["a"].push_back(aa);
        e.rows.variables["w"].push_back(*w_lo + (*w_hi - *w_lo) * k / 5.0);
        e.rows.variables["quantity"].push_back(quantity);
        e.sigma.push_back(s.example.channel_sigma[static_cast<std::size_t>(quantity - 1)]);
      }
      out.push_back(e);
    };
    const std::string range = "over the data's range of w";
    for (int q = swimmer::kSpeed; q <= swimmer::kTetherMoment; ++q) {
      for (const auto& [dd, aa] : settings) sweep(q, dd, aa, range);
    }
    for (const double dd : {0.05, 0.085, 0.12}) {
      double aa = settings.front().second, best = 1e300;
      for (const auto& [ds, as] : settings) {
        if (std::abs(ds - dd) < best) best = std::abs(ds - dd), aa = as;
      }
      sweep(swimmer::kSpeed, dd, aa, range + " (a new amplitude setting)");
      sweep(swimmer::kYaw, dd, aa, range + " (a new amplitude setting)");
    }
    return out;
  }

  // The rows `at` of one operating point (that of rows[at[0]]), under its mutex.
  static bool evaluate_point(const std::vector<Swimmer>& rows, const std::vector<std::size_t>& at, const double* p,
                             double* residuals, double* jacobian) {
    using namespace swimmer;
    using Jet = CoefficientJet;
    const OperatingPoint& op = *rows[at.front()].point;
    const std::lock_guard<std::mutex> lock(op.mutex);
    PointCache& c = op.cache;
    if (!c.valid || std::memcmp(c.p.data(), p, sizeof(double) * kNumCoefficients) != 0) {
      c = PointCache{};
      std::copy(p, p + kNumCoefficients, c.p.begin());
      c.valid = true;
    }
    Jet pj[kNumCoefficients];
    for (int k = 0; k < kNumCoefficients; ++k) pj[k] = Jet(p[k], k);
    for (const std::size_t i : at) {
      const Swimmer& row = rows[i];
      const Jet* value = nullptr;  // the row's output with derivatives (Jacobian evaluations)
      double plain = 0.0;          // its output (value evaluations)
      if (row.quantity >= kSideForce) {  // the head held still: no steady state to solve
        if (jacobian == nullptr) {
          if (!c.tether_done) c.tether = tether_loads(op.body, op.schedule, coefficients_from(p));
          c.tether_done = true;
          plain = row.quantity == kSideForce ? c.tether.side_force : c.tether.moment;
        } else {
          if (!c.tether_jet_done) c.tether_jet = tether_loads(op.body, op.schedule, coefficients_from(pj));
          c.tether_jet_done = true;
          value = row.quantity == kSideForce ? &c.tether_jet.side_force : &c.tether_jet.moment;
        }
      } else {
        if (!c.steady_done) c.steady_ok = steady_state(op, coefficients_from(p), c.steady);
        c.steady_done = true;
        if (!c.steady_ok) return false;
        const int q = row.quantity - 1;
        if (jacobian == nullptr) {
          const double values[3] = {c.steady.outputs.speed, c.steady.outputs.yaw, c.steady.outputs.sway};
          plain = values[q];
        } else {
          if (!c.steady_jet_done) c.steady_jet_ok = orbit_derivatives(op, c.steady, pj, c.steady_jet);
          c.steady_jet_done = true;
          if (!c.steady_jet_ok) return false;
          value = &c.steady_jet[q];
        }
      }
      if (jacobian == nullptr) {
        residuals[i] = plain - row.observed;
      } else {
        residuals[i] = value->a - row.observed;
        for (int k = 0; k < kNumCoefficients; ++k) jacobian[i * kNumCoefficients + k] = value->v[k];
      }
    }
    return true;
  }

  // Speed, yaw and sway with derivatives in `p` (Jets), as operator() forms them: one period in Jets
  // from the converged state (held fixed), then the implicit function theorem.
  template <typename T>
  static bool orbit_derivatives(const swimmer::OperatingPoint& op, const swimmer::SteadyState& steady, const T* p,
                                T out[3]) {
    using namespace swimmer;
    T x0[3], xT[3];
    for (int k = 0; k < 3; ++k) x0[k] = T(steady.orbit.x0(k));
    Outputs<T> o{};
    if (!integrate_period(op.body, op.schedule, coefficients_from(p), x0, xT, &o)) return false;
    T change[3];  // ∂x(T)/∂p · dp: the scalar part (the orbit's residual, ≤ 1e-10) dropped
    for (int k = 0; k < 3; ++k) change[k] = xT[k] - T(scalar_value(xT[k]));
    const T values[3] = {o.speed, o.yaw, o.sway};
    for (int q = 0; q < 3; ++q) {
      out[q] = values[q];
      for (int k = 0; k < 3; ++k) {
        T dx0 = T(0.0);
        for (int j = 0; j < 3; ++j) dx0 += steady.resolvent(k, j) * change[j];
        out[q] += steady.d_outputs_d_x0(q, k) * dx0;
      }
    }
    return true;
  }

  // The shipped cards' choices (documented in README.md, "The swimmer model").
  static std::map<std::string, double> example_constants() {
    return {{"rho", 1000.0},
            {"epsilon", 0.1309},
            {"head_mass", 5.043},
            {"tail_inertia_scale", 0.01},
            {"depth_head", 0.17},
            {"depth_tail_front", 0.12},
            {"depth_tail_rear", 0.06},
            {"depth_fin", 0.20},
            {"width_ratio", 0.5},
            {"axial_added_mass_ratio", 0.1},
            {"friction_reference", 1.0},
            {"joint_weight_exponent", 0.0},
            {"group2_first_link", 1.0},
            {"group3_first_link", 4.0},
            {"group4_first_link", 7.0},
            {"group5_first_link", 10.0},
            {"steps_per_period", 64.0}};
  }
};

}  // namespace fitbench::models
