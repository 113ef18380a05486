#include "fitbench/sim/physics.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "fitbench/errors.h"
#include "fitbench/models/bode.h"
#include "fitbench/models/ipmc.h"
#include "fitbench/models/ipmc_fin.h"

namespace fitbench::sim {
namespace {

constexpr double kTwoPi = 6.283185307179586476925;

struct State {
  double x1 = 0.0, v1 = 0.0, x2 = 0.0, v2 = 0.0;
};

State axpy(const State& y, double a, const State& k) {
  return {y.x1 + a * k.x1, y.v1 + a * k.v1, y.x2 + a * k.x2, y.v2 + a * k.v2};
}

void check(bool ok, const std::string& what, const std::string& rule) {
  if (!ok) throw InputError("simulate: ring-down " + what, rule);
}

// The equations of motion and one RK4 step, with the direction of motion `s` of x1 held fixed
// (when located) and x1 frozen once stuck.
class RingDown {
 public:
  explicit RingDown(const RingDownPhysics& p) : p_(p), located_(p.Delta > 0.0 || p.kappa > 0.0) {}

  bool located() const { return located_; }
  bool stuck() const { return stuck_; }

  // The spring force over ω² [m] (the linear spring with its amplitude-dependent terms).
  double spring_shape(double x) const {
    if (p_.e1 == 0.0) return x * (1.0 + p_.beta * x * x);
    return x * (1.0 + p_.e1 * std::fabs(x) + p_.beta * x * x);
  }

  State rhs(const State& y, double t) const {
    State d;
    if (!stuck_) {
      const double w2 = p_.omega * p_.omega;
      const double spring = w2 * spring_shape(y.x1);
      double a = -2.0 * p_.zeta * p_.omega * y.v1 - spring;
      if (p_.force_amplitude != 0.0 && t < p_.force_end) {
        a += p_.force_amplitude * std::sin(p_.force_omega * t + p_.force_phase);
      }
      if (located_) {
        a -= p_.kappa * s_ * y.v1 * y.v1 + w2 * p_.Delta * s_;
      } else {
        a -= p_.kappa * std::fabs(y.v1) * y.v1;
      }
      d.x1 = y.v1;
      d.v1 = a;
    }
    d.x2 = y.v2;
    d.v2 = -2.0 * p_.zeta2 * p_.omega2 * y.v2 - p_.omega2 * p_.omega2 * y.x2;
    return d;
  }

  // One RK4 step of length h from the state y at time t.
  State rk4(const State& y, double t, double h) const {
    const State k1 = rhs(y, t);
    const State k2 = rhs(axpy(y, 0.5 * h, k1), t + 0.5 * h);
    const State k3 = rhs(axpy(y, 0.5 * h, k2), t + 0.5 * h);
    const State k4 = rhs(axpy(y, h, k3), t + h);
    return {y.x1 + h / 6.0 * (k1.x1 + 2.0 * k2.x1 + 2.0 * k3.x1 + k4.x1),
            y.v1 + h / 6.0 * (k1.v1 + 2.0 * k2.v1 + 2.0 * k3.v1 + k4.v1),
            y.x2 + h / 6.0 * (k1.x2 + 2.0 * k2.x2 + 2.0 * k3.x2 + k4.x2),
            y.v2 + h / 6.0 * (k1.v2 + 2.0 * k2.v2 + 2.0 * k3.v2 + k4.v2)};
  }

  // At a velocity zero of x1 (and at the release): stick, or move off against the spring force.
  void turn(State& y, double t) {
    y.v1 = 0.0;
    const double spring = spring_shape(y.x1);  // spring force / ω², [m]
    if (std::fabs(spring) <= p_.Delta) {
      stuck_ = true;
      stick_time_ = t;
    } else {
      s_ = spring > 0.0 ? -1.0 : 1.0;
    }
  }

  // One substep of length h from time t; locates the velocity zeros of x1 inside it.
  void substep(State& y, double t, double h, RingDownTrajectory& out) {
    if (!located_ || stuck_) {
      y = rk4(y, t, h);
      return;
    }
    double done = 0.0;
    while (done < h && !stuck_) {
      const double rest = h - done;
      const State end = rk4(y, t + done, rest);
      const bool event = s_ * end.v1 < 0.0 || (s_ * end.v1 == 0.0 && s_ * y.v1 > 0.0);
      if (!event) {
        y = end;
        return;
      }
      // Bisection on the step length: s·v1 > 0 at `lo` (or lo = 0), <= 0 at `hi`.
      double lo = 0.0, hi = rest;
      const double tolerance = h * 0x1.0p-45;
      while (hi - lo > tolerance) {
        const double mid = 0.5 * (lo + hi);
        if (s_ * rk4(y, t + done, mid).v1 > 0.0) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
      y = rk4(y, t + done, hi);
      done += hi;
      const double t_turn = t + done;
      turn(y, t_turn);
      out.turning_t.push_back(t_turn);
      out.turning_x1.push_back(y.x1);
    }
    if (stuck_ && done < h) y = rk4(y, t + done, h - done);  // the second mode goes on
  }

  double stick_time() const { return stick_time_; }

 private:
  const RingDownPhysics& p_;
  bool located_;
  double s_ = 0.0;
  bool stuck_ = false;
  double stick_time_ = -1.0;
};

}  // namespace

RingDownTrajectory integrate_ring_down(const RingDownPhysics& p, const std::vector<double>& times) {
  check(std::isfinite(p.omega) && p.omega > 0.0, "omega", "must be > 0");
  check(std::isfinite(p.zeta) && p.zeta >= 0.0, "zeta", "must be >= 0");
  check(std::isfinite(p.kappa) && p.kappa >= 0.0, "kappa", "must be >= 0");
  check(std::isfinite(p.beta) && std::isfinite(p.e1), "e1, beta", "must be finite");
  // The spring stays restoring, with a positive stiffness, over the swing 0 <= r <= |X1| (a softening
  // spring has no stable large swings).
  for (int k = 0; k <= 1000; ++k) {
    const double r = std::fabs(p.X1) * k / 1000.0;
    check(1.0 + p.e1 * r + p.beta * r * r > 0.0 && 1.0 + 2.0 * p.e1 * r + 3.0 * p.beta * r * r > 0.0, "e1, beta",
          "must keep 1 + e1 r + beta r^2 > 0 and 1 + 2 e1 r + 3 beta r^2 > 0 for 0 <= r <= |X1| (a softening "
          "spring has no stable large swings)");
  }
  check(std::isfinite(p.force_amplitude) && std::isfinite(p.force_phase) && !std::isnan(p.force_end), "force",
        "amplitude and phase must be finite, the end time a number");
  check(p.force_amplitude == 0.0 || (std::isfinite(p.force_omega) && p.force_omega > 0.0), "force_omega",
        "must be > 0 with a force");
  check(p.force_amplitude == 0.0 || (p.Delta == 0.0 && p.e1 == 0.0 && p.beta == 0.0), "force",
        "is simulated with a linear spring and no friction only");
  check(p.q == 0.0, "q", "needs ambient_ring_down (the exact discretisation), not the RK4 integrator");
  check(std::isfinite(p.Delta) && p.Delta >= 0.0, "Delta", "must be >= 0");
  check(std::isfinite(p.X1) && std::isfinite(p.X2), "X1, X2", "must be finite");
  check(std::isfinite(p.zeta2) && p.zeta2 >= 0.0, "zeta2", "must be >= 0");
  check(p.X2 == 0.0 || (std::isfinite(p.omega2) && p.omega2 > 0.0), "omega2", "must be > 0 with a second mode");
  check(std::isfinite(p.offset) && std::isfinite(p.drift), "offset, drift", "must be finite");
  for (std::size_t i = 0; i < times.size(); ++i) {
    check(std::isfinite(times[i]) && times[i] >= 0.0 && (i == 0 || times[i] >= times[i - 1]), "times",
          "must be finite, >= 0 and non-decreasing (row " + std::to_string(i) + ")");
  }

  double omega_max = p.omega * std::sqrt(std::max(1.0, 1.0 + 2.0 * p.e1 * std::fabs(p.X1) + 3.0 * p.beta * p.X1 * p.X1));
  if (p.X2 != 0.0) omega_max = std::max(omega_max, p.omega2);
  if (p.force_amplitude != 0.0) omega_max = std::max(omega_max, p.force_omega);
  if (p.zeta > 1.0) omega_max = std::max(omega_max, p.omega * (p.zeta + std::sqrt(p.zeta * p.zeta - 1.0)));
  const double h_period = kTwoPi / omega_max / 200.0;

  RingDownTrajectory out;
  RingDown model(p);
  State y{p.X1, 0.0, p.X2, 0.0};
  if (model.located()) model.turn(y, 0.0);
  double t = 0.0;
  for (const double t_next : times) {
    const double gap = t_next - t;
    if (gap > 0.0) {
      const auto n = static_cast<std::size_t>(std::max(10.0, std::ceil(gap / h_period)));
      const double h = gap / static_cast<double>(n);
      out.max_substep = std::max(out.max_substep, h);
      for (std::size_t k = 0; k < n; ++k) model.substep(y, t + static_cast<double>(k) * h, h, out);
      t = t_next;
    }
    out.x1.push_back(y.x1);
    out.v1.push_back(y.v1);
    out.x2.push_back(y.x2);
    out.v2.push_back(y.v2);
  }
  out.stick_time = model.stick_time();
  return out;
}

std::vector<double> ring_down_signal(const RingDownPhysics& p, const std::vector<double>& times, double sigma,
                                     core::NormalSource& noise) {
  if (!(sigma >= 0.0)) throw InputError("simulate: noise sigma", "must be >= 0");
  if (p.q > 0.0) {  // the ambient-forced first mode: process noise first, then the measurement noise
    const std::vector<double> x1 = ambient_ring_down(p, times, noise);
    std::vector<double> y(times.size());
    for (std::size_t i = 0; i < times.size(); ++i) {
      y[i] = x1[i] + p.offset + p.drift * times[i] + sigma * noise.next();
    }
    return y;
  }
  const RingDownTrajectory r = integrate_ring_down(p, times);
  std::vector<double> y(times.size());
  for (std::size_t i = 0; i < times.size(); ++i) {
    y[i] = r.x1[i] + r.x2[i] + p.offset + p.drift * times[i] + sigma * noise.next();
  }
  return y;
}

namespace {

void check_ar(const ArNoise& n) {
  if (!(std::isfinite(n.innovation_sigma) && n.innovation_sigma >= 0.0)) {
    throw InputError("simulate: AR noise innovation sigma", "must be finite and >= 0");
  }
  // Step-down (reverse Levinson) recursion: the AR polynomial is stationary iff every reflection
  // coefficient has |k_m| < 1.
  std::vector<double> a = n.coefficients;
  for (const double c : a) {
    if (!std::isfinite(c)) throw InputError("simulate: AR noise coefficients", "must be finite");
  }
  for (std::size_t m = a.size(); m >= 1; --m) {
    const double k = a[m - 1];
    if (!(std::fabs(k) < 1.0)) {
      throw InputError("simulate: AR noise coefficients", "not stationary (a root of 1 - sum phi_k z^k on or inside the unit circle)");
    }
    std::vector<double> b(m - 1);
    for (std::size_t j = 0; j + 1 < m; ++j) b[j] = (a[j] + k * a[m - 2 - j]) / (1.0 - k * k);
    a = b;
  }
}

}  // namespace

std::vector<double> ar_autocovariance(const ArNoise& n, std::size_t max_lag) {
  check_ar(n);
  const std::size_t p = n.coefficients.size();
  const auto& phi = n.coefficients;
  // Unknowns γ_0..γ_p: γ_k − Σ_j φ_j γ_{|k−j|} = σ_e² [k = 0], solved by Gaussian elimination with
  // partial pivoting.
  const std::size_t m = p + 1;
  std::vector<std::vector<double>> M(m, std::vector<double>(m + 1, 0.0));
  for (std::size_t k = 0; k < m; ++k) {
    M[k][k] += 1.0;
    for (std::size_t j = 1; j <= p; ++j) {
      const std::size_t lag = k > j ? k - j : j - k;
      M[k][lag] -= phi[j - 1];
    }
    M[k][m] = k == 0 ? n.innovation_sigma * n.innovation_sigma : 0.0;
  }
  for (std::size_t c = 0; c < m; ++c) {
    std::size_t pivot = c;
    for (std::size_t r = c + 1; r < m; ++r) {
      if (std::fabs(M[r][c]) > std::fabs(M[pivot][c])) pivot = r;
    }
    std::swap(M[c], M[pivot]);
    if (M[c][c] == 0.0) throw InputError("simulate: AR noise coefficients", "Yule-Walker system is singular");
    for (std::size_t r = 0; r < m; ++r) {
      if (r == c) continue;
      const double f = M[r][c] / M[c][c];
      for (std::size_t k = c; k <= m; ++k) M[r][k] -= f * M[c][k];
    }
  }
  std::vector<double> gamma(std::max(max_lag, p) + 1);
  for (std::size_t k = 0; k < m; ++k) gamma[k] = M[k][m] / M[k][k];
  for (std::size_t k = m; k < gamma.size(); ++k) {
    double g = 0.0;
    for (std::size_t j = 1; j <= p; ++j) g += phi[j - 1] * gamma[k - j];
    gamma[k] = g;
  }
  gamma.resize(max_lag + 1);
  return gamma;
}

double ar_innovation_sigma(const std::vector<double>& coefficients, double stationary_sigma) {
  if (!(std::isfinite(stationary_sigma) && stationary_sigma >= 0.0)) {
    throw InputError("simulate: AR noise sigma", "must be finite and >= 0");
  }
  const double unit_variance = ar_autocovariance({coefficients, 1.0, 0}, 0)[0];
  return stationary_sigma / std::sqrt(unit_variance);
}

std::vector<double> ar_noise(const ArNoise& n, std::size_t count, core::NormalSource& source) {
  check_ar(n);
  const std::size_t p = n.coefficients.size();
  std::vector<double> history(p, 0.0);  // history[k] = n_{i−1−k}
  std::vector<double> out;
  out.reserve(count);
  for (std::size_t i = 0; i < n.burn_in + count; ++i) {
    double v = n.innovation_sigma * source.next();
    for (std::size_t k = 0; k < p; ++k) v += n.coefficients[k] * history[k];
    if (p > 0) {
      for (std::size_t k = p - 1; k > 0; --k) history[k] = history[k - 1];
      history[0] = v;
    }
    if (i >= n.burn_in) out.push_back(v);
  }
  return out;
}

std::vector<double> ring_down_signal(const RingDownPhysics& p, const std::vector<double>& times, const ArNoise& noise,
                                     core::NormalSource& source) {
  check(p.q == 0.0, "q", "ambient forcing is simulated with white measurement noise only");
  const RingDownTrajectory r = integrate_ring_down(p, times);
  const std::vector<double> n = ar_noise(noise, times.size(), source);
  std::vector<double> y(times.size());
  for (std::size_t i = 0; i < times.size(); ++i) y[i] = r.x1[i] + r.x2[i] + p.offset + p.drift * times[i] + n[i];
  return y;
}

OscillatorStep oscillator_step(double omega, double zeta, double q, double dt) {
  check(std::isfinite(omega) && omega > 0.0, "omega", "must be > 0");
  check(std::isfinite(zeta) && zeta > 0.0 && zeta < 1.0, "zeta", "must be in (0, 1) under ambient forcing");
  check(std::isfinite(q) && q >= 0.0, "q", "must be >= 0");
  check(std::isfinite(dt) && dt >= 0.0, "time step", "must be >= 0");
  const double sigma = zeta * omega;
  const double omega_d = omega * std::sqrt(1.0 - zeta * zeta);
  const double e = std::exp(-sigma * dt), c = std::cos(omega_d * dt), s = std::sin(omega_d * dt);
  OscillatorStep out;
  out.Phi = {e * (c + sigma / omega_d * s), e * s / omega_d, -e * omega * omega / omega_d * s,
             e * (c - sigma / omega_d * s)};
  // Q = P∞ − Φ P∞ Φᵀ, P∞ = diag(px, pv).
  const double px = q / (4.0 * zeta * omega * omega * omega), pv = q / (4.0 * zeta * omega);
  const auto& F = out.Phi;
  const double q11 = px - (F[0] * F[0] * px + F[1] * F[1] * pv);
  const double q12 = -(F[0] * F[2] * px + F[1] * F[3] * pv);
  const double q22 = pv - (F[2] * F[2] * px + F[3] * F[3] * pv);
  out.Q = {std::max(0.0, q11), q12, q12, std::max(0.0, q22)};
  return out;
}

std::vector<double> ambient_ring_down(const RingDownPhysics& p, const std::vector<double>& times,
                                      core::NormalSource& noise) {
  check(p.kappa == 0.0 && p.e1 == 0.0 && p.beta == 0.0 && p.Delta == 0.0 && p.X2 == 0.0 && p.force_amplitude == 0.0,
        "ambient forcing", "is simulated for the linear first mode only (no kappa, e1, beta, Delta, second mode or force)");
  check(std::isfinite(p.X1), "X1", "must be finite");
  for (std::size_t i = 0; i < times.size(); ++i) {
    check(std::isfinite(times[i]) && times[i] >= 0.0 && (i == 0 || times[i] >= times[i - 1]), "times",
          "must be finite, >= 0 and non-decreasing (row " + std::to_string(i) + ")");
  }
  std::vector<double> x(times.size());
  double z0 = p.X1, z1 = 0.0, t = 0.0;
  double cached_dt = -1.0;
  OscillatorStep step;
  double l11 = 0.0, l21 = 0.0, l22 = 0.0;  // Cholesky factor of Q
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double dt = times[i] - t;
    if (dt > 0.0) {
      if (dt != cached_dt) {
        step = oscillator_step(p.omega, p.zeta, p.q, dt);
        cached_dt = dt;
        l11 = std::sqrt(step.Q[0]);
        l21 = l11 > 0.0 ? step.Q[1] / l11 : 0.0;
        l22 = std::sqrt(std::max(0.0, step.Q[3] - l21 * l21));
      }
      const double n1 = noise.next(), n2 = noise.next();
      const auto& F = step.Phi;
      const double a = F[0] * z0 + F[1] * z1 + l11 * n1;
      const double b = F[2] * z0 + F[3] * z1 + l21 * n1 + l22 * n2;
      z0 = a;
      z1 = b;
      t = times[i];
    }
    x[i] = z0;
  }
  return x;
}

double drag_force(const DragPhysics& p, double U) {
  return 0.5 * p.rho * p.C_D * p.S * U * U + p.b * U + p.c * U * std::sqrt(U) + p.F0;
}

std::vector<double> drag_signal(const DragPhysics& p, const std::vector<double>& speeds, double sigma,
                                core::NormalSource& noise) {
  if (!(sigma >= 0.0)) throw InputError("simulate: noise sigma", "must be >= 0");
  if (!(p.C_D >= 0.0 && p.S > 0.0 && p.rho > 0.0 && p.b >= 0.0 && p.c >= 0.0 && std::isfinite(p.F0))) {
    throw InputError("simulate: drag physics", "needs C_D, b, c >= 0, S, rho > 0 and a finite F0");
  }
  std::vector<double> F(speeds.size());
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    if (!(speeds[i] >= 0.0)) throw InputError("simulate: drag speeds", "must be >= 0 (row " + std::to_string(i) + ")");
    F[i] = drag_force(p, speeds[i]) + sigma * noise.next();
  }
  return F;
}

namespace {

constexpr double kHalfPi = 1.57079632679489661923;

void check_sigma(double sigma) {
  if (!(sigma >= 0.0 && std::isfinite(sigma))) throw InputError("simulate: noise sigma", "must be finite and >= 0");
}

void check_tail(const TailPhysics& p) {
  if (!(p.k > 0.0 && p.k <= kHalfPi)) throw InputError("simulate: tail k", "must be in (0, pi/2] rad");
  if (!std::isfinite(p.b)) throw InputError("simulate: tail b", "must be finite");
  if (!(p.theta_limit > 0.0)) throw InputError("simulate: tail theta_limit", "must be > 0 (infinity: no stop)");
}

void check_links(const LinkTailPhysics& p) {
  const bool servo = p.drive == LinkTailPhysics::Drive::servo;
  const double f = servo ? p.servo.f : p.cam.f;
  const LinkAngles& a = servo ? p.servo.A : p.cam.lambda;
  const LinkAngles& ph = servo ? p.servo.Delta : p.cam.delta;
  if (!(std::isfinite(f) && f > 0.0)) throw InputError("simulate: link tail f", "must be > 0");
  for (std::size_t j = 0; j < kLinks; ++j) {
    if (!(std::isfinite(a[j]) && a[j] >= 0.0)) {
      throw InputError("simulate: link tail " + std::string(servo ? "A" : "lambda") + std::to_string(j + 1),
                       "must be finite and >= 0");
    }
    if (!std::isfinite(ph[j])) {
      throw InputError("simulate: link tail " + std::string(servo ? "Delta" : "delta") + std::to_string(j + 1),
                       "must be finite");
    }
  }
}

}  // namespace

double tail_angle(const TailPhysics& p, double gamma) {
  check_tail(p);
  const double free = p.k * std::sin(gamma);
  return p.b + std::max(-p.theta_limit, std::min(p.theta_limit, free));
}

std::vector<double> tail_signal(const TailPhysics& p, const std::vector<double>& gammas, double sigma,
                                core::NormalSource& noise) {
  check_sigma(sigma);
  check_tail(p);
  std::vector<double> theta(gammas.size());
  for (std::size_t i = 0; i < gammas.size(); ++i) {
    if (!std::isfinite(gammas[i])) {
      throw InputError("simulate: tail disc angles", "must be finite (row " + std::to_string(i) + ")");
    }
    theta[i] = tail_angle(p, gammas[i]) + sigma * noise.next();
  }
  return theta;
}

LinkAngles harmonic_link_angles(const HarmonicLinksPhysics& p, double t) {
  LinkAngles out{};
  for (std::size_t j = 0; j < kLinks; ++j) out[j] = p.A[j] * std::sin(kTwoPi * p.f * t + p.Delta[j]);
  return out;
}

double cam_joint_angle(double lambda, double delta, double f, double t) {
  return std::atan(lambda * std::sin(kTwoPi * f * t + delta));
}

LinkAngles cam_chain_angles(const CamChainPhysics& p, double t) {
  LinkAngles out{};
  double sum = 0.0;
  for (std::size_t j = 0; j < kLinks; ++j) {
    sum += cam_joint_angle(p.lambda[j], p.delta[j], p.f, t);
    out[j] = sum;
  }
  return out;
}

HarmonicLinksPhysics small_angle_links(const CamChainPhysics& p) {
  HarmonicLinksPhysics out;
  out.f = p.f;
  double re = 0.0, im = 0.0;
  for (std::size_t j = 0; j < kLinks; ++j) {
    re += p.lambda[j] * std::cos(p.delta[j]);
    im += p.lambda[j] * std::sin(p.delta[j]);
    out.A[j] = std::hypot(re, im);
    out.Delta[j] = std::atan2(im, re);  // in [−π, π]; atan2 gives −π only for im = −0, turned to π below
    if (out.Delta[j] == -kTwoPi / 2.0) out.Delta[j] = kTwoPi / 2.0;
  }
  return out;
}

LinkAngles link_angles(const LinkTailPhysics& p, double t) {
  return p.drive == LinkTailPhysics::Drive::servo ? harmonic_link_angles(p.servo, t) : cam_chain_angles(p.cam, t);
}

std::array<std::vector<double>, kLinks> link_signal(const LinkTailPhysics& p, const std::vector<double>& times,
                                                    double sigma, core::NormalSource& noise) {
  check_sigma(sigma);
  check_links(p);
  std::vector<LinkAngles> clean(times.size());
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i])) {
      throw InputError("simulate: link tail times", "must be finite (row " + std::to_string(i) + ")");
    }
    clean[i] = link_angles(p, times[i]);
  }
  std::array<std::vector<double>, kLinks> out;
  for (std::size_t j = 0; j < kLinks; ++j) {  // channel after channel
    out[j].resize(times.size());
    for (std::size_t i = 0; i < times.size(); ++i) out[j][i] = clean[i][j] + sigma * noise.next();
  }
  return out;
}

namespace {

void check_bode(const BodePhysics& p) {
  const std::size_t n = p.model == "ipmc" ? models::Ipmc::kNumParameters
                        : p.model == "ipmc_fin" ? models::IpmcFin::kNumParameters
                                                : 0;
  if (n == 0) throw InputError("simulate: Bode model", "must be ipmc or ipmc_fin (got '" + p.model + "')");
  if (p.parameters.size() != n) {
    throw InputError("simulate: Bode parameters", p.model + " needs " + std::to_string(n) + " (got " +
                                                      std::to_string(p.parameters.size()) + ")");
  }
  for (const double v : p.parameters) {
    if (!std::isfinite(v)) throw InputError("simulate: Bode parameters", "must be finite");
  }
  if (!(std::isfinite(p.tau_d) && p.tau_d >= 0.0)) throw InputError("simulate: Bode tau_d", "must be >= 0");
  if (!(p.b_br >= 0.0 && p.b_br < 1.0)) throw InputError("simulate: Bode b_br", "must be in [0, 1)");
  if (p.b_br > 0.0 && !(std::isfinite(p.tau_br) && p.tau_br > 0.0)) {
    throw InputError("simulate: Bode tau_br", "must be > 0 with back-relaxation");
  }
  check_sigma(p.level_sigma_dB);
  check_sigma(p.phase_sigma);
}

models::Observations bode_constants(const BodePhysics& p) {
  models::Observations obs;
  obs.constants = p.constants;
  return obs;
}

const char* const kBodeConstants[] = {"L", "W", "h", "T", "C_minus"};
const char* const kFinConstants[] = {"L0", "L1", "b0", "b1", "rho"};

}  // namespace

std::complex<double> bode_response(const BodePhysics& p, double f_hz) {
  check_bode(p);
  if (!(std::isfinite(f_hz) && f_hz > 0.0)) throw InputError("simulate: Bode frequency", "must be > 0");
  for (const char* c : kBodeConstants) {
    if (!p.constants.count(c)) throw InputError("simulate: Bode constants", std::string("missing ") + c);
  }
  const models::Observations obs = bode_constants(p);
  const models::ipmc_detail::BeamConstants beam = models::ipmc_detail::BeamConstants::from(obs);
  models::Complex<double> H;
  if (p.model == "ipmc") {
    const models::Ipmc row{f_hz, models::bode::kMagnitude, 1.0, beam};
    H = row.response(p.parameters.data(), f_hz).w_per_V;
  } else {
    for (const char* c : kFinConstants) {
      if (!p.constants.count(c)) throw InputError("simulate: Bode constants", std::string("missing ") + c);
    }
    const models::IpmcFin row{f_hz,
                              models::bode::kMagnitude,
                              1.0,
                              beam,
                              {obs.constant("L0"), obs.constant("L1"), obs.constant("b0"), obs.constant("b1")},
                              obs.constant("rho")};
    H = row.response(p.parameters.data(), f_hz).w_per_V;
  }
  const double omega = kTwoPi * f_hz;
  std::complex<double> out(H.re, H.im);
  if (p.tau_d > 0.0) out *= std::polar(1.0, -omega * p.tau_d);
  if (p.b_br > 0.0) out *= 1.0 - p.b_br / std::complex<double>(1.0, omega * p.tau_br);
  return out;
}

BodeSignal bode_signal(const BodePhysics& p, const std::vector<double>& frequencies, core::NormalSource& noise) {
  check_bode(p);
  std::vector<std::complex<double>> H(frequencies.size());
  for (std::size_t i = 0; i < frequencies.size(); ++i) {
    if (i > 0 && !(frequencies[i] > frequencies[i - 1])) {
      throw InputError("simulate: Bode frequencies", "must increase (row " + std::to_string(i) + ")");
    }
    H[i] = bode_response(p, frequencies[i]);
    if (!(std::abs(H[i]) > 0.0) || !std::isfinite(std::abs(H[i]))) {
      throw InputError("simulate: Bode response", "zero or not finite at row " + std::to_string(i));
    }
  }
  BodeSignal out;
  out.magnitude.resize(H.size());
  out.phase.resize(H.size());
  for (std::size_t i = 0; i < H.size(); ++i) {  // levels first
    out.magnitude[i] = std::abs(H[i]) * std::pow(10.0, p.level_sigma_dB * noise.next() / 20.0);
  }
  double previous = 0.0;
  for (std::size_t i = 0; i < H.size(); ++i) {  // then phases, unwrapped along the grid
    double phi = std::arg(H[i]);
    if (i > 0) phi -= kTwoPi * std::round((phi - previous) / kTwoPi);
    previous = phi;
    out.phase[i] = phi + p.phase_sigma * noise.next();
  }
  return out;
}

}  // namespace fitbench::sim
