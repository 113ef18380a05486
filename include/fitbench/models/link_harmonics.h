#pragma once
// Model `link_harmonics`: the absolute angles of the three links of a multi-link tail, measured
// together, each a harmonic of one common frequency.
//
//     p_j(t) = A_j sin(2π f t + Δ_j),   j = 1, 2, 3          (004 eqs. 1 and 9, Table 2)
//
// Multi-output data (models/model.h, ModelSpec::channels): the card maps the channels p1, p2, p3
// (one column each, angles) and t; the loader stacks them into rows of (t, link, p).
// Variables:  t     time                                  [s]    (input)
//             link  which link a row is (1, 2, 3)          [1]    (set by the loader)
//             p     measured absolute angle of that link  [rad]  (output; channels p1, p2, p3)
// Parameters (order of the block):
//   0  f        common frequency         [Hz]   bounds [0, ∞)
//   1  A1       amplitude of link 1      [rad]  bounds [0, π/2]   2  Delta1  phase of link 1  [rad]
//   3  A2       amplitude of link 2      [rad]  bounds [0, π/2]   4  Delta2  phase of link 2  [rad]
//   5  A3       amplitude of link 3      [rad]  bounds [0, π/2]   6  Delta3  phase of link 3  [rad]
//   (phases bounded to [−2π, 2π] and reported in (−π, π])
// Constants (card `constants`, optional):
//   d  length of each link  [m]   (004: 0.1 m) — enables the heave of the fin joint.
// Derived: the cam parameters of the chain that would produce these harmonics, solved exactly in
// phasors (kinematics.h, not the paper's eqs. 14/16): lambda_j (= h/L of cam j) [1] and delta_j [rad];
// with d: the heave amplitude [m] and phase [rad] of the fin joint (004 eq. 17, fundamental of
// y = d sin p1 + d sin p2) and the pitch–heave phase (heave phase − Δ3) [deg].
//
// The frequency makes the cost multimodal; the data-driven start takes the dominant frequency of the
// most active link, refines it on a ±5% band by variable projection (amplitudes and phases of every
// link by linear least squares at each trial frequency) and returns the best.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "fitbench/models/kinematics.h"
#include "fitbench/models/model.h"
#include "fitbench/models/signal_estimates.h"

namespace fitbench::models {

// The data of a three-link tail, shared by link_harmonics and cam_joint: input t [s], the absolute
// link angles p1, p2, p3 [rad] as channels of the output p, stacked with `link` = 1, 2, 3.
inline void declare_link_angle_data(ModelSpec& s) {
  s.inputs = {{"t", "s", "time"}};
  s.output = {"p", "rad", "absolute link angle"};
  s.channels = {{"p1", "rad", "angle of link 1"}, {"p2", "rad", "angle of link 2"}, {"p3", "rad", "angle of link 3 (fin)"}};
  s.channel_variable = "link";
  s.time_series = true;
}

struct LinkHarmonics {
  static constexpr int kNumParameters = 7;
  static constexpr int kLinks = 3;

  double t_s;     // observed time
  int link;       // 1, 2 or 3
  double p_rad;   // observed absolute angle of that link

  // Angle of link j (1-based) at this row's time.
  template <typename T>
  T link_angle(const T* p, int j) const {
    using std::sin;
    return p[2 * j - 1] * sin(2.0 * kinematics::kPi * t_s * p[0] + p[2 * j]);
  }
  // Phase argument 2π f t + Δ_j of link j.
  template <typename T>
  T link_phase(const T* p, int j) const {
    return 2.0 * kinematics::kPi * t_s * p[0] + p[2 * j];
  }

  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    residual[0] = link_angle(p, link) - p_rad;
    return true;
  }

  static ModelSpec spec() {
    ModelSpec s;
    s.name = "link_harmonics";
    s.title = "Link angles of a three-link tail, harmonics of one frequency";
    s.equation = "p_j = A_j sin(2 pi f t + Delta_j), j = 1..3";
    s.reference = "004 eqs. 1, 9 and Table 2; eq. 17 for the heave";
    declare_link_angle_data(s);
    const double half_pi = kinematics::kPi / 2, two_pi = 2 * kinematics::kPi;
    s.parameters = {{"f", "Hz", 1.0, 0.0, kInf, "common frequency"},
                    {"A1", "rad", 0.1, 0.0, half_pi, "amplitude of link 1"},
                    {"Delta1", "rad", 0.0, -two_pi, two_pi, "phase of link 1"},
                    {"A2", "rad", 0.1, 0.0, half_pi, "amplitude of link 2"},
                    {"Delta2", "rad", 0.0, -two_pi, two_pi, "phase of link 2"},
                    {"A3", "rad", 0.1, 0.0, half_pi, "amplitude of link 3"},
                    {"Delta3", "rad", 0.0, -two_pi, two_pi, "phase of link 3"}};
    s.constants = {{"d", "m", false, "length of each link (004: 0.1 m)"}};
    // 004 Table 2 at f = 1 Hz, two periods at 50 samples per second.
    s.example.parameters = {1.0, 0.074, 0.0, 0.519, -0.49, 0.585, -1.33};
    s.example.constants = {{"d", 0.1}};
    s.example.input_min = 0.0;
    s.example.input_max = 1.98;
    s.example.points = 100;
    return s;
  }

  static LinkHarmonics observation(const Observations& data, std::size_t i) {
    return LinkHarmonics{data.variable("t")[i], static_cast<int>(data.variable("link")[i]), data.variable("p")[i]};
  }

  static std::vector<double> initial_guess(const Observations& data);

  static void canonicalize(std::vector<double>& p) {
    for (int j = 1; j <= kLinks; ++j) p[2 * j] = kinematics::wrap_angle(p[2 * j]);
  }

  static std::vector<DerivedValue> derived(const std::vector<double>& p, const Observations& data) {
    std::vector<kinematics::Harmonic> links;
    for (int j = 1; j <= kLinks; ++j) links.push_back({p[2 * j - 1], p[2 * j]});
    const auto cams = kinematics::cam_from_link_harmonics(links);
    std::vector<DerivedValue> out;
    for (int j = 1; j <= kLinks; ++j) {
      const std::string n = std::to_string(j);
      out.push_back({"lambda" + n, cams[j - 1].amplitude, "1", "cam " + n + " h/L: lambda_j e^{i delta_j} = A_j e^{i Delta_j} - A_{j-1} e^{i Delta_{j-1}}"});
      out.push_back({"delta" + n, cams[j - 1].phase_rad, "rad", "cam " + n + " phase (same phasor relation)"});
    }
    if (data.has_constant("d")) {
      const auto heave = kinematics::heave_fundamental(links, 2, data.constant("d"));
      out.push_back({"heave_amplitude", heave.amplitude, "m", "fin-joint heave, fundamental of d sin p1 + d sin p2 (004 eq. 17)"});
      out.push_back({"heave_phase", heave.phase_rad, "rad", "phase of the fin-joint heave (004 eq. 17)"});
      out.push_back({"pitch_heave_phase", kinematics::wrap_angle(heave.phase_rad - p[6]) * 180.0 / kinematics::kPi, "deg",
                     "heave phase minus the fin's pitch phase Delta3"});
    }
    return out;
  }
};

// Variable projection at one frequency: amplitudes and phases of every link by linear least
// squares; returns the residual sum of squares and writes the parameters (f first) to `p`.
inline double link_harmonics_project(const Observations& data, double f, std::vector<double>& p) {
  const auto& t = data.variable("t");
  const auto& link = data.variable("link");
  const auto& y = data.variable("p");
  p.assign(LinkHarmonics::kNumParameters, 0.0);
  p[0] = f;
  double rss = 0.0;
  for (int j = 1; j <= LinkHarmonics::kLinks; ++j) {
    double ss = 0, sc = 0, cc = 0, ys = 0, yc = 0, yy = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (static_cast<int>(link[i]) != j) continue;
      const double w = 2.0 * kinematics::kPi * f * t[i];
      const double s = std::sin(w), c = std::cos(w);
      ss += s * s, sc += s * c, cc += c * c, ys += y[i] * s, yc += y[i] * c, yy += y[i] * y[i];
    }
    const double det = ss * cc - sc * sc;
    if (!(det > 0.0)) continue;
    const double a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;
    p[2 * j - 1] = std::hypot(a, b);
    p[2 * j] = std::atan2(b, a);
    rss += yy - (a * ys + b * yc);
  }
  return rss;
}

inline std::vector<double> LinkHarmonics::initial_guess(const Observations& data) {
  const auto& t = data.variable("t");
  const auto& link = data.variable("link");
  const auto& y = data.variable("p");
  // The most active link's own rows, in time order.
  int best_link = 0;
  double best_var = -1.0;
  for (int j = 1; j <= kLinks; ++j) {
    double s = 0, s2 = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (static_cast<int>(link[i]) == j) s += y[i], s2 += y[i] * y[i], ++n;
    }
    const double var = n ? s2 / n - (s / n) * (s / n) : -1.0;
    if (var > best_var) best_var = var, best_link = j;
  }
  std::vector<std::pair<double, double>> rows;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (static_cast<int>(link[i]) == best_link) rows.push_back({t[i], y[i]});
  }
  std::sort(rows.begin(), rows.end());
  if (rows.size() < 4) return {};
  std::vector<double> tt, yy;
  for (const auto& r : rows) tt.push_back(r.first), yy.push_back(r.second);
  const double omega = dominant_angular_frequency(tt, yy);
  if (!(omega > 0.0)) return {};
  const double f0 = omega / (2.0 * kinematics::kPi);
  std::vector<double> best, trial;
  double best_rss = kInf;
  constexpr int kSteps = 200;
  for (int k = 0; k <= kSteps; ++k) {
    const double f = f0 * (0.95 + 0.1 * k / kSteps);
    const double rss = link_harmonics_project(data, f, trial);
    if (rss < best_rss) best_rss = rss, best = trial;
  }
  return best;
}

}  // namespace fitbench::models
