#pragma once
// The integrator shared by the effects of model `decay` that change its equation of motion
// (decay_quadratic_damping.h, decay_amplitude_stiffness.h): not an effect itself.
//
// Each such effect predicts y = f(t) + (x_e(t) − x_0(t)), f the base model's closed form (decay.h),
// x_e the effect's equation of motion x'' = a_e(x, x') and x_0 the linear one x'' = −2ζω x' − ω² x,
// both integrated from the base model's own state at t = 0, x(0) = x0, x'(0) = v0 (base parameters
// 0 and 3), with IDENTICAL RK4 steps. The discretisation error then cancels to first order in the
// effect, and where a_e equals the linear acceleration bit for bit (the effect at its null) the two
// trajectories are the same floating-point computation, so the extended model equals the base model
// exactly (values and Jacobian).
//
// Grid: classical RK4 on t_k = k h (k h ≤ |t|, backwards for negative times), h a power of two from
// step() below (from the scalar parts of the parameters; not differentiated: it is piecewise
// constant). Each row branches off the grid point below its time with one partial step of
// τ = |t| − k h < h, so its value depends only on the parameters and its own time: rows may come in
// any order, one row alone (the row cost) equals the batch to the bit, and a power-of-two h keeps
// k h and τ exact. Cost: one grid step per h of the record plus one partial step per row, for both
// trajectories. More than kMaxGridSteps grid steps, or a trajectory that overflows, returns false.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <ceres/jet.h>

#include "fitbench/models/decay.h"

// Inline Eigen's Jet arithmetic into the RK4 step whatever the translation unit's inlining budget
// (left out of line it made the quadratic-damping step 3-6x slower).
#if defined(__GNUC__) || defined(__clang__)
#define FITBENCH_DECAY_ODE_FLATTEN __attribute__((flatten))
#else
#define FITBENCH_DECAY_ODE_FLATTEN
#endif

namespace fitbench::models::decay_ode {

// Grid steps allowed per direction before an evaluation gives up.
inline constexpr double kMaxGridSteps = 1e7;

// The largest power of two ≤ (2π/ω) / (64 max(1, factor)), or 0 when there is none (ω not positive
// and finite). `factor` is how many times faster than ω the fastest time scale of the motion is
// (a drag rate, a stiffened spring's frequency, the fast real rate 2ζω of an overdamped response).
inline double step(double omega, double factor) {
  constexpr double kTwoPi = 6.283185307179586476925;
  if (!(omega > 0.0) || !std::isfinite(omega)) return 0.0;
  const double f = factor > 1.0 && std::isfinite(factor) ? factor : 1.0;
  const double h_max = kTwoPi / omega / (64.0 * f);
  if (!(h_max > 0.0) || !std::isfinite(h_max)) return 0.0;
  int e = 0;
  std::frexp(h_max, &e);  // h_max = m 2^e, m in [0.5, 1)
  return std::ldexp(1.0, e - 1);
}

// The amplitude scale of the base model's initial state, √(x0² + (v0/ω)²) (0 when ω is not positive).
inline double amplitude(double x0, double omega, double v0) {
  return omega > 0.0 ? std::hypot(x0, v0 / omega) : std::abs(x0);
}

// Both trajectories: the effect's (x, v) and the linear one (x_lin, v_lin).
template <typename T>
struct State {
  T x, v, x_lin, v_lin;
};

// One classical RK4 step of length dt for both trajectories; damping = −2ζω, stiffness = −ω²,
// accel(x, v, damping, stiffness) the effect's acceleration, the linear one damping v + stiffness x.
template <typename T, typename Accel>
FITBENCH_DECAY_ODE_FLATTEN void rk4(State<T>& s, double dt, const T& damping, const T& stiffness, const Accel& accel) {
  const double half = 0.5 * dt, sixth = dt / 6.0;
  {
    const T x = s.x, v = s.v;
    const T a1 = accel(x, v, damping, stiffness);
    const T v2 = v + half * a1;
    const T x2 = x + half * v;
    const T a2 = accel(x2, v2, damping, stiffness);
    const T v3 = v + half * a2;
    const T x3 = x + half * v2;
    const T a3 = accel(x3, v3, damping, stiffness);
    const T v4 = v + dt * a3;
    const T x4 = x + dt * v3;
    const T a4 = accel(x4, v4, damping, stiffness);
    s.x = x + sixth * (v + 2.0 * (v2 + v3) + v4);
    s.v = v + sixth * (a1 + 2.0 * (a2 + a3) + a4);
  }
  {
    const T x = s.x_lin, v = s.v_lin;
    const T a1 = damping * v + stiffness * x;
    const T v2 = v + half * a1;
    const T x2 = x + half * v;
    const T a2 = damping * v2 + stiffness * x2;
    const T v3 = v + half * a2;
    const T x3 = x + half * v2;
    const T a3 = damping * v3 + stiffness * x3;
    const T v4 = v + dt * a3;
    const T x4 = x + dt * v3;
    const T a4 = damping * v4 + stiffness * x4;
    s.x_lin = x + sixth * (v + 2.0 * (v2 + v3) + v4);
    s.v_lin = v + sixth * (a1 + 2.0 * (a2 + a3) + a4);
  }
}

// r[i] = base residual of row i + (x_e(t_i) − x_0(t_i)), step h > 0. visit(x) is called with the
// scalar position of the effect's trajectory at every grid point and row reached (an effect uses it
// to check its physical range). Returns false on a bad step, too many steps or overflow.
template <typename T, typename Accel, typename Visit>
bool integrate(const std::vector<Decay>& rows, const T* base, double h, const Accel& accel, const Visit& visit, T* r) {
  if (!(h > 0.0) || !std::isfinite(h)) return false;
  const std::size_t n = rows.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (!rows[i](base, &r[i])) return false;  // the base model's residual, bit for bit
  }
  const T& zeta = base[1];
  const T& omega = base[2];
  State<T> start;
  start.x = base[0];
  start.v = base[3];
  start.x_lin = start.x;
  start.v_lin = start.v;
  const T damping = -2.0 * zeta * omega;
  const T stiffness = -(omega * omega);

  // Rows forward (t ≥ 0) and backward (t < 0) from 0, each in order of |t|.
  std::vector<std::size_t> forward, backward;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(rows[i].t_s)) return false;
    (rows[i].t_s < 0.0 ? backward : forward).push_back(i);
  }
  const auto by_time = [&](std::size_t a, std::size_t b) {
    const double ta = std::abs(rows[a].t_s), tb = std::abs(rows[b].t_s);
    return ta < tb || (ta == tb && a < b);
  };
  std::sort(forward.begin(), forward.end(), by_time);
  std::sort(backward.begin(), backward.end(), by_time);
  visit(Decay::scalar(start.x));
  for (const auto* list : {&forward, &backward}) {
    const double direction = list == &forward ? 1.0 : -1.0;
    State<T> s = start;
    double k = 0.0;  // grid index of s (an integer, exact in a double)
    for (std::size_t i : *list) {
      const double span = std::abs(rows[i].t_s);
      const double ki = std::floor(span / h);  // exact when h is a power of two (step())
      if (ki > kMaxGridSteps) return false;
      for (; k < ki; k += 1.0) {
        rk4(s, direction * h, damping, stiffness, accel);
        visit(Decay::scalar(s.x));
      }
      const double tau = span - ki * h;  // in [0, h); exact when h is a power of two
      State<T> at = s;
      if (tau > 0.0) rk4(at, direction * tau, damping, stiffness, accel);
      visit(Decay::scalar(at.x));
      r[i] += at.x - at.x_lin;
      if (!std::isfinite(Decay::scalar(r[i]))) return false;
    }
  }
  return true;
}

}  // namespace fitbench::models::decay_ode

#undef FITBENCH_DECAY_ODE_FLATTEN
