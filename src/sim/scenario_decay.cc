#include "scenario_family.h"

#include <cstddef>
#include <tuple>
#include <utility>

namespace fitbench::sim::scenario_detail {
namespace {

// --- decay: ring-down of a cantilever, displacement against time ---

// ψ = atan2(ζ, √(1−ζ²)): a release from rest is A e^{−ζωt} cos(ω_d t − ψ) with A = X / cos ψ.
double release_phase(double zeta) { return std::atan2(zeta, std::sqrt(1.0 - zeta * zeta)); }

Signal decay_signal(const Scenario& s, const std::vector<double>& x, core::NormalSource& noise) {
  if (!s.ar.coefficients.empty()) return {ring_down_signal(s.ring, x, s.ar, noise)};
  return {ring_down_signal(s.ring, x, s.sigma, noise)};
}

bool forced(const Scenario& s) { return s.ring.force_amplitude != 0.0; }

// The first mode's state at the end of the force, integrated on the record's own sample times (the
// same RK4 substeps as the data, not one long gap with coarser ones).
RingDownTrajectory state_at_force_end(const Scenario& s) {
  std::vector<double> times;
  for (std::size_t i = 0; static_cast<double>(i) / s.sample_rate < s.ring.force_end; ++i) {
    times.push_back(static_cast<double>(i) / s.sample_rate);
  }
  times.push_back(s.ring.force_end);
  return integrate_ring_down(s.ring, times);
}
bool ambient(const Scenario& s) { return s.ring.q > 0.0; }

// The homogeneous linear first mode x'' + 2ζωx' + ω²x = 0 carried from the state (x, v) at time t0 to
// time t (any sign of t − t0; under-, critically and overdamped): the state at t.
std::pair<double, double> free_linear_state(double omega, double zeta, double x, double v, double dt) {
  const double sigma = zeta * omega;
  const double e = std::exp(-sigma * dt);
  double g, gdot;  // the impulse response g(dt) (g(0) = 0, g'(0) = 1) and its derivative
  if (zeta < 1.0) {
    const double wd = omega * std::sqrt(1.0 - zeta * zeta);
    g = e * std::sin(wd * dt) / wd;
    gdot = e * (std::cos(wd * dt) - sigma / wd * std::sin(wd * dt));
  } else if (zeta == 1.0) {
    g = e * dt;
    gdot = e * (1.0 - sigma * dt);
  } else {
    const double wh = omega * std::sqrt(zeta * zeta - 1.0);
    g = e * std::sinh(wh * dt) / wh;
    gdot = e * (std::cosh(wh * dt) - sigma / wh * std::sinh(wh * dt));
  }
  // x(t) = x (g' + 2σ g) + v g, v(t) = −ω² x g + v g'
  return {x * (gdot + 2.0 * sigma * g) + v * g, -omega * omega * x * g + v * gdot};
}

// The steady-state response x_p = X_p sin(ω_f t + φ_f − θ) of the linear first mode to the force
// a_f sin(ω_f t + φ_f): its value and velocity at t = 0.
std::pair<double, double> forced_particular_at_zero(const RingDownPhysics& p) {
  const double wf = p.force_omega;
  const double re = p.omega * p.omega - wf * wf, im = 2.0 * p.zeta * p.omega * wf;
  const double amplitude = p.force_amplitude / std::hypot(re, im), lag = std::atan2(im, re);
  return {amplitude * std::sin(p.force_phase - lag), amplitude * wf * std::cos(p.force_phase - lag)};
}

void decay_settings(const Scenario& s, json& j) {
  const RingDownPhysics& p = s.ring;
  // The keys of the first ring-downs (decay_100..104) only, unless a newer term is in use.
  if (p.e1 != 0.0) j["e1"] = quantity(p.e1, "1/m");
  if (forced(s)) {
    j["force_amplitude"] = quantity(p.force_amplitude, "m/s^2");
    j["force_omega"] = quantity(p.force_omega, "rad/s");
    j["force_phase"] = quantity(p.force_phase, "rad");
    if (std::isfinite(p.force_end)) {
      j["force_end"] = quantity(p.force_end, "s");
      const RingDownTrajectory r = state_at_force_end(s);
      j["x_at_force_end"] = quantity(r.x1.back(), "m");
      j["v_at_force_end"] = quantity(r.v1.back(), "m/s");
    } else {
      j["force_end"] = "none (the force acts through the whole record)";
    }
  }
  if (ambient(s)) {
    j["q"] = quantity(p.q, "m^2/s^3");
    j["stationary_std_of_x"] = quantity(std::sqrt(p.q / (4.0 * p.zeta * p.omega * p.omega * p.omega)), "m");
  }
  j["omega"] = quantity(p.omega, "rad/s");
  j["zeta"] = quantity(p.zeta, "1");
  j["kappa"] = quantity(p.kappa, "1/m");
  j["beta"] = quantity(p.beta, "1/m^2");
  j["Delta"] = quantity(p.Delta, "m");
  j["X1"] = quantity(p.X1, "m");
  j["X2"] = quantity(p.X2, "m");
  j["omega2"] = quantity(p.omega2, "rad/s");
  j["zeta2"] = quantity(p.zeta2, "1");
  j["sensor_offset"] = quantity(p.offset, "m");
  j["sensor_drift"] = quantity(p.drift, "m/s");
  j["sample_rate"] = quantity(s.sample_rate, "Hz");
  j["integrator"] =
      ambient(s) ? "exact discretisation of the linear stochastic oscillator over each sample gap: state transition "
                   "Phi = exp(A dt) and process-noise covariance Q = P_inf - Phi P_inf Phi^T, P_inf = diag(q/(4 zeta "
                   "omega^3), q/(4 zeta omega)), the noise drawn as L (n1, n2) with L the Cholesky factor of Q "
                   "(fitbench/sim/physics.h)"
                 : "classical RK4 from rest at t = 0, substep = sample spacing / n with n >= 10 and substep <= "
                   "(shortest period)/200; velocity zeros of x1 located by bisection when Delta > 0 or kappa > 0 "
                   "(fitbench/sim/physics.h)";
}

json decay_base_truth(const Scenario& s) {
  const RingDownPhysics& p = s.ring;
  // A release from rest at X1: x0 = X1, v0 = 0. With Coulomb friction the first swing runs about the
  // equilibrium shifted by Delta towards the release (coulomb_friction's segment 0 is the base model
  // shifted by -sign(D1) Delta = +sign(X1) Delta), so the base model's x0 = X1 - sign(X1) Delta.
  double x0 = p.X1 - std::copysign(p.Delta, p.X1), v0 = 0.0;
  if (forced(s) && std::isfinite(p.force_end)) {
    // A forced start: the free decay after the release, carried back to t = 0.
    const RingDownTrajectory r = state_at_force_end(s);
    std::tie(x0, v0) = free_linear_state(p.omega, p.zeta, r.x1.back(), r.v1.back(), -p.force_end);
  } else if (forced(s)) {
    // A force through the whole record: physics = base model + the steady-state forced response.
    const auto [xp, vp] = forced_particular_at_zero(p);
    x0 = p.X1 - xp;
    v0 = -vp;
  }
  return {{"x0", quantity(x0, "m")},
          {"zeta", quantity(p.zeta, "1")},
          {"omega", quantity(p.omega, "rad/s")},
          {"v0", quantity(v0, "m/s")},
          {"offset", quantity(p.offset, "m")}};
}

json decay_effect_truth(const Scenario& s) {
  const std::string& e = s.effect;
  if (e == "quadratic_damping") return {{"kappa", quantity(s.ring.kappa, "1/m")}};
  if (e == "coulomb_friction") return {{"Delta", quantity(s.ring.Delta, "m")}};
  if (e == "drift") return {{"d", quantity(s.ring.drift, "m/s")}};
  if (e == "second_mode") {
    const double psi2 = release_phase(s.ring.zeta2);
    return {{"A2", quantity(s.ring.X2 / std::cos(psi2), "m")},
            {"zeta2", quantity(s.ring.zeta2, "1")},
            {"ratio", quantity(s.ring.omega2 / s.ring.omega, "1")},
            {"phi2", quantity(-psi2, "rad")}};
  }
  if (e == "outside_library:hardening_spring") {
    return {{"beta", quantity(s.ring.beta, "1/m^2")},
            {"note", "no effect of the library has this parameter: beta of the simulated spring force "
                     "omega^2 x1 (1 + beta x1^2)"}};
  }
  if (e == "amplitude_stiffness") {
    return {{"e1", quantity(s.ring.e1, "1/m")}, {"e3", quantity(s.ring.beta, "1/m^2")}};
  }
  if (e == "ambient_forcing") return {{"q", quantity(s.ring.q, "m^2/s^3")}};
  if (e == "forced_start") return {{"t_release", quantity(s.ring.force_end, "s")}};
  if (e == "outside_library:periodic_forcing") {
    const auto [xp, vp] = forced_particular_at_zero(s.ring);
    const double wf = s.ring.force_omega, w = s.ring.omega;
    return {{"force_amplitude", quantity(s.ring.force_amplitude, "m/s^2")},
            {"force_omega", quantity(wf, "rad/s")},
            {"force_phase", quantity(s.ring.force_phase, "rad")},
            {"response_amplitude",
             quantity(s.ring.force_amplitude / std::hypot(w * w - wf * wf, 2.0 * s.ring.zeta * w * wf), "m")},
            {"response_at_t0", quantity(xp, "m")},
            {"response_velocity_at_t0", quantity(vp, "m/s")},
            {"note", "no effect of the library describes a steady sinusoid at force_omega (ratio force_omega/omega "
                     "below second_mode's 2.5): the physics is the base truth plus the steady-state response "
                     "A sin(force_omega t + force_phase - theta), tan theta = 2 zeta omega force_omega/(omega^2 - "
                     "force_omega^2)"}};
  }
  no_truth(s);
}

std::string decay_physics(const Scenario& s) {
  const RingDownPhysics& p = s.ring;
  const std::string noise = s.ar.coefficients.empty()
                                ? "plus Gaussian noise (fitbench::core::NormalSource)"
                                : "plus autoregressive noise n_i = sum_k phi_k n_(i-k) + innovation_sigma e_i, e_i "
                                  "Gaussian (fitbench::core::NormalSource), run from zeros through a burn-in of " +
                                      std::to_string(s.ar.burn_in) + " samples before the first recorded one (see noise)";
  if (ambient(s)) {
    return "ring-down of a cantilever released from rest at x1 = X1 under random ambient forcing: x1'' + 2 zeta omega "
           "x1' + omega^2 x1 = w(t), w Gaussian white noise of two-sided power spectral density q (E w(t) w(s) = q "
           "delta(t - s)), simulated by the exact discretisation of this linear stochastic oscillator over each "
           "sample gap (the stationary variance of x1 is q/(4 zeta omega^3)); sensor y = x1 + offset + drift t " +
           noise + "; the base model decay is the deterministic free response with a sensor offset";
  }
  if (forced(s) || p.e1 != 0.0 || !s.ar.coefficients.empty()) {
    return "ring-down of a cantilever from rest at x1 = X1, x2 = X2 at t = 0: x1'' + 2 zeta omega x1' + kappa |x1'| "
           "x1' + omega^2 x1 (1 + e1 |x1| + beta x1^2) = -omega^2 Delta sign(x1') + force_amplitude sin(force_omega t "
           "+ force_phase) for t < force_end (sticking at a velocity zero where |x1 (1 + e1 |x1| + beta x1^2)| <= "
           "Delta), x2'' + 2 zeta2 omega2 x2' + omega2^2 x2 = 0, integrated by RK4; sensor y = x1 + x2 + offset + "
           "drift t " +
           noise + "; the base model decay is the linear free first mode with a sensor offset";
  }
  return "ring-down of a cantilever released from rest at x1 = X1, x2 = X2: x1'' + 2 zeta omega x1' + kappa "
         "|x1'| x1' + omega^2 x1 (1 + beta x1^2) = -omega^2 Delta sign(x1') (sticking at a velocity zero "
         "where |x1 (1 + beta x1^2)| <= Delta), x2'' + 2 zeta2 omega2 x2' + omega2^2 x2 = 0, integrated by "
         "RK4; sensor y = x1 + x2 + offset + drift t plus Gaussian noise (fitbench::core::NormalSource); "
         "the base model decay is the linear first mode with a sensor offset";
}

}  // namespace

Family decay_family() {
  return {"decay", {"t", "t_s", "s", "s", 1.0}, {{"y", "y_mm", "mm", "m", 1000.0}}, "y", "", time_axis, decay_signal,
          no_constants, no_card_constants, decay_settings, decay_base_truth, decay_effect_truth, decay_physics};
}

}  // namespace fitbench::sim::scenario_detail
