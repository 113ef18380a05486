#pragma once
// The periodic steady state of a periodically forced ODE, by shooting with Newton's method on the
// period map. Physics-free: any swimmer (or other forced system) that can integrate one period reuses
// it; models/swimmer_physics.h is the first.
//
// Contract. The caller provides the period map x(0) ↦ x(T) of an N-dimensional state as a generic
// callable `map(const S* x0, S* xT)`, called with S = double and with S = ceres::Jet<double, N>
// (the state's own derivatives: the Jet pass gives the monodromy matrix Φ_x = ∂x(T)/∂x(0)
// exactly, up to rounding, without finite differences). It returns false when the integration
// refuses the point (non-finite values); the solve then fails.
//   1. `warmup_periods` periods in doubles from `x0` (a damped system forgets most of its start);
//   2. Newton: x ← x + (I − Φ_x)⁻¹ (x(T) − x), each iteration one Jet pass, until
//      ‖x(T) − x‖∞ ≤ tolerance · max(‖x‖∞, scale) (`scale`: the caller's size of the state, so that
//      a state near zero is judged in its own units);
//   3. then `extra_steps` more Newton steps (quadratic convergence: the state is then exact to
//      rounding). Without them the state's last digits would depend on how many iterations the
//      rule took, so that the solution would jump by the tolerance between neighbouring parameter
//      values — noise a least-squares solver sees once it is that close (a fit to noise-free data
//      then never meets its own convergence test).
// On success the LAST call of `map` was the Jet pass at the returned `x0`, whose residual met the
// rule: a caller that stashed that pass's other outputs (e.g. a mean speed and its derivatives with
// respect to x0) may use them, and `monodromy` is Φ_x at that point (what the implicit function
// theorem needs: dx0/dp = (I − Φ_x)⁻¹ ∂x(T)/∂p).
// Failure (not an exception; nothing here throws): `converged` false with `residual` the last
// ‖x(T) − x‖∞, after max_newton_iterations, a non-finite step, a singular I − Φ_x (a neutrally
// stable orbit, e.g. no damping at all), or a refused map.
#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>
#include <ceres/jet.h>

namespace fitbench::models {

struct PeriodicOrbitOptions {
  int warmup_periods = 2;
  int max_newton_iterations = 30;
  double tolerance = 1e-10;  // relative, see the header comment
  double scale = 1.0;        // the state's typical size, in its own units
  int extra_steps = 1;       // Newton steps after the rule is met
};

template <int N>
struct PeriodicOrbit {
  Eigen::Matrix<double, N, 1> x0 = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, N, N> monodromy = Eigen::Matrix<double, N, N>::Zero();
  int newton_iterations = 0;
  double residual = 0.0;  // ‖x(T) − x0‖∞ at x0
  bool converged = false;
};

template <int N, typename Map>
PeriodicOrbit<N> solve_periodic_orbit(Map&& map, const double* start, const PeriodicOrbitOptions& options) {
  using Jet = ceres::Jet<double, N>;
  PeriodicOrbit<N> orbit;
  double x[N], xT[N];
  std::copy(start, start + N, x);
  for (int k = 0; k < options.warmup_periods; ++k) {
    if (!map(static_cast<const double*>(x), xT)) return orbit;
    std::copy(xT, xT + N, x);
  }
  int extra = options.extra_steps;
  for (int it = 0; it < options.max_newton_iterations + options.extra_steps; ++it) {
    Jet xj[N], xTj[N];
    for (int i = 0; i < N; ++i) xj[i] = Jet(x[i], i);
    if (!map(static_cast<const Jet*>(xj), xTj)) return orbit;
    Eigen::Matrix<double, N, 1> r;
    double size = options.scale;
    for (int i = 0; i < N; ++i) {
      r(i) = xTj[i].a - x[i];
      size = std::max(size, std::abs(x[i]));
      for (int j = 0; j < N; ++j) orbit.monodromy(i, j) = xTj[i].v[j];
    }
    orbit.residual = r.cwiseAbs().maxCoeff();
    orbit.newton_iterations = it;
    for (int i = 0; i < N; ++i) orbit.x0(i) = x[i];
    if (!std::isfinite(orbit.residual)) return orbit;
    const bool met = orbit.residual <= options.tolerance * size;
    if (met && extra == 0) {
      orbit.converged = true;
      return orbit;
    }
    if (met) --extra;
    const Eigen::Matrix<double, N, N> A = Eigen::Matrix<double, N, N>::Identity() - orbit.monodromy;
    Eigen::FullPivLU<Eigen::Matrix<double, N, N>> lu(A);
    if (!lu.isInvertible()) return orbit;
    const Eigen::Matrix<double, N, 1> step = lu.solve(r);
    if (!step.allFinite()) return orbit;
    for (int i = 0; i < N; ++i) x[i] += step(i);
  }
  return orbit;
}

}  // namespace fitbench::models
