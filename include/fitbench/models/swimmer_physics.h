#pragma once
// Planar multibody dynamics of a multi-link swimmer with prescribed joint angles (002 §3.2–3.4), and
// its periodic steady swimming. Header-only; the hydrodynamic coefficients are templated on T
// (double or ceres::Jet) so that the `swimmer` model (swimmer.h) can be differentiated by Ceres.
//
// ---- The chain (002 eq. 12, Table 3) -------------------------------------------------------------
// Links L0 (head) … L10 (caudal fin), joined by ten revolute joints J1 … J10. Link i has its own frame
// with origin at its front joint (the head's at its nose) and x axis along the link TOWARDS THE TAIL
// (002 eq. 12: the next joint sits at +l_i on x). Link i spans s ∈ [0, l_i] on its x axis; its
// centre of mass is at s = c_i; m_i, I_i (about the centre of mass, yaw axis) from 002 Table 3.
// Pose of link i in the head frame: angle φ_i = Σ_{j≤i} q_j, origin p_i = p_{i−1} + l_{i−1}(cos φ_{i−1},
// sin φ_{i−1}). The head is free in surge, sway and yaw; the joint angles are prescribed.
//
// ---- Tail law (002 eqs. 9–11, Table 2) -----------------------------------------------------------
// θ(t) = k sin(w t), k = cos ε (d − (√2/2) d) / a: one disc turn is one tail cycle, tail frequency
// w/2π. θ is the tail's total bending; joint j carries q_j = ω_j θ with ω_j ∝ j^e, Σ ω_j = 1
// (e = joint_weight_exponent; e = 0: equal angles, 002's constant curvature).
//
// ---- Kinetic energy, fluid included (Kirchhoff) --------------------------------------------------
// Body twist of link i in its own frame V_i = (u_i, v_i, r_i) (velocity of the frame origin, yaw
// rate). With the head's twist V_0: V_i = A_i V_0 + η_i, A_i = [[Rᵢᵀ, Rᵢᵀ(−p_y, p_x)ᵀ], [0, 0, 1]],
// η_i = (Rᵢᵀ ṗ_i, φ̇_i) the motion of the joints. T = ½ Σ V_iᵀ (M_i + c_m,g(i) Â_i) V_i with
//   M_i = [[m, 0, 0], [0, m, m c], [0, m c, I + m c²]]                       (002 eq. 25, planar)
//   Â_i = [[κ a l, 0, 0], [0, a l, a l²/2], [0, a l²/2, a l³/3]],  a = ρ π (h_i/2)²
// Â_i is strip theory's lateral added mass of a section of depth h_i (a flat plate or thin ellipse
// moving normal to itself, per unit length) integrated along the link about its origin, and κ a l
// its axial added mass (κ = axial_added_mass_ratio). The added-mass forces of 002 eq. 21 (−M_ad V̇,
// and the Coriolis and Munk terms γ_ad) are the Kirchhoff forces of this energy; they need no
// formula of their own: the equations below conserve the body-plus-fluid momentum exactly.
//
// ---- Equations of motion (reduced: Euler–Poincaré / Kirchhoff in the head frame) -----------------
// π = ∂T/∂V_0 = 𝕀(t) V_0 + b(t),  𝕀 = Σ A_iᵀ 𝕄_i A_i,  b = Σ A_iᵀ 𝕄_i η_i  (𝕄_i = M_i + c_m Â_i),
// the momentum of body and fluid in the head frame: (P_x, P_y) linear, L angular about the nose.
//   Ṗ_x = F_x + r_0 P_y,   Ṗ_y = F_y − r_0 P_x,   L̇ = N − (u_0 P_y − v_0 P_x),
//   ψ̇ = r_0,  (ẋ, ẏ) = R(ψ) (u_0, v_0)                       (world pose of the head's frame)
// where (F_x, F_y, N) = Σ A_iᵀ w_i is the viscous wrench on the head frame (N about the nose) and
//   w_i = (−½ ρ c_f,g S_i |u_i| u_i,  −½ ρ c_d,g h_i ∫₀^{l_i} |v(s)| v(s) ds,  −½ ρ c_d,g h_i ∫₀^{l_i} s |v(s)| v(s) ds),
//   v(s) = v_i + r_i s: axial friction on a reference area S_i and lateral quadratic drag
// integrated along the link (4-point Gauss–Legendre per link: exact while v(s) keeps its sign,
// continuously differentiable always). The world momentum of body and fluid, R(ψ)(P_x, P_y) and
// L + r_nose × R(ψ)(P_x, P_y), is then constant when c_d = c_f = 0 (tests/models/swimmer_physics_test.cc
// checks that from the link velocities, independently of these equations).
// The choices 002 leaves open are named in SwimmerChoices below (the `swimmer` model's constants).
//
// ---- Numerics ------------------------------------------------------------------------------------
// Classical RK4 with `steps` equal steps per tail period (fixed: smooth in the parameters, so that
// derivatives through it are those of one deterministic map). Its order is about 3.5 here, not 4:
// |v| v has a jump in its second derivative where v(s) changes sign (64 steps: speed to 4e-5
// relative, tests/models/swimmer_test.cc); the prescribed motion is sampled once
// per operating point at the 2·steps + 1 times RK4 needs (Schedule). The steady state is the fixed
// point of the period map of π (periodic_orbit.h): the dynamics of π do not depend on the pose.
//
// ---- Outputs over one period of the steady state (Outputs) -----------------------------------------
// With the head's pose sampled at the steps t_k = k T/steps, k = 0 … steps − 1, ψ̄ their mean
// heading and Δ the displacement of the nose over the period:
//   speed  U = −Δ·(cos ψ̄, sin ψ̄)/T  [m/s]: mean forward speed (the nose points along −x)
//   yaw    first-harmonic amplitude of ψ(t) at the tail frequency [rad], after removing the linear
//          trend ψ(T) t/T (a net turn per period, zero for the symmetric gait)
//   sway   first-harmonic amplitude of the lateral excursion of the head's centre of mass from the
//          line of mean heading, trend removed the same way [m]
// (trapezoidal sums on the periodic samples, spectrally accurate), and net_rotation ψ(T) − ψ(0).
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <ceres/jet.h>

#include "fitbench/constants.h"

namespace fitbench::models::swimmer {

// The value of a double or of a (nested) Jet, without its derivatives.
inline double scalar_value(double x) { return x; }
template <typename J, int N>
double scalar_value(const ceres::Jet<J, N>& x) {
  return scalar_value(x.a);
}

inline constexpr int kLinks = 11;
inline constexpr int kJoints = 10;
inline constexpr int kGroups = 5;

// 002 Table 3: m_i [kg], l_i [m], c_i [m], I_i,z [1e-4 kg m²].
struct LinkRow {
  double mass_kg, length_m, com_m, inertia_1e4_kg_m2;
};
inline constexpr LinkRow kTable3[kLinks] = {
    {5.043, 0.467, 0.198, 967}, {0.138, 0.031, 0.021, 29}, {0.130, 0.031, 0.021, 27}, {0.126, 0.031, 0.021, 26},
    {0.119, 0.031, 0.021, 25},  {0.113, 0.031, 0.021, 24}, {0.108, 0.031, 0.021, 23}, {0.103, 0.031, 0.018, 22},
    {0.093, 0.031, 0.015, 21},  {0.066, 0.031, 0.012, 15}, {0.209, 0.137, 0.099, 12}};

// What 002 leaves open, each a constant of the `swimmer` card (SI).
struct SwimmerChoices {
  double rho_kg_m3 = 1000.0;
  double head_mass_kg = kTable3[0].mass_kg;  // Table 3: 5.043 (Table 1's 8.25 kg total would need 7.043)
  double tail_inertia_scale = 1.0;           // multiplies Table 3's I_z of L1–L9 (0.01: read as 1e-6 kg m²)
  double depth_head_m = 0.17;                // section depth (vertical extent) of L0
  double depth_tail_front_m = 0.12;          // of L1; L1…L9 taper linearly to depth_tail_rear
  double depth_tail_rear_m = 0.06;           // of L9
  double depth_fin_m = 0.20;                 // span of the caudal fin L10
  double width_ratio = 0.5;                  // section width / depth (frontal reference area only)
  double axial_added_mass_ratio = 0.1;       // κ
  int friction_reference = 1;                // S_i: 1 = both flanks 2 h_i l_i; 2 = frontal π h_i (width_ratio h_i)/4
  double joint_weight_exponent = 0.0;        // e
  std::array<int, kGroups> group_first_link = {0, 1, 4, 7, 10};  // 002: L0, L1–3, L4–6, L7–9, L10
};

// The body as the equations use it.
struct Body {
  double rho = 1000.0;
  std::array<double, kLinks> mass{}, length{}, com{}, inertia{}, depth{}, friction_area{};
  double axial_added_mass_ratio = 0.0;
  std::array<int, kLinks> group{};
  std::array<double, kJoints> joint_weight{};
  double total_mass() const {
    double m = 0.0;
    for (double v : mass) m += v;
    return m;
  }
};

inline Body make_body(const SwimmerChoices& c) {
  Body b;
  b.rho = c.rho_kg_m3;
  b.axial_added_mass_ratio = c.axial_added_mass_ratio;
  for (int i = 0; i < kLinks; ++i) {
    b.mass[i] = i == 0 ? c.head_mass_kg : kTable3[i].mass_kg;
    b.length[i] = kTable3[i].length_m;
    b.com[i] = kTable3[i].com_m;
    b.inertia[i] = kTable3[i].inertia_1e4_kg_m2 * 1e-4 * (i >= 1 && i <= 9 ? c.tail_inertia_scale : 1.0);
    if (i == 0) {
      b.depth[i] = c.depth_head_m;
    } else if (i == kLinks - 1) {
      b.depth[i] = c.depth_fin_m;
    } else {
      b.depth[i] = c.depth_tail_front_m + (c.depth_tail_rear_m - c.depth_tail_front_m) * (i - 1) / 8.0;
    }
    b.friction_area[i] = c.friction_reference == 2 ? kPi * b.depth[i] * c.width_ratio * b.depth[i] / 4.0
                                                   : 2.0 * b.depth[i] * b.length[i];
    int g = 0;
    for (int k = 1; k < kGroups; ++k) {
      if (i >= c.group_first_link[k]) g = k;
    }
    b.group[i] = g;
  }
  double sum = 0.0;
  for (int j = 0; j < kJoints; ++j) sum += b.joint_weight[j] = std::pow(j + 1.0, c.joint_weight_exponent);
  for (double& w : b.joint_weight) w /= sum;
  return b;
}

using Matrix3 = Eigen::Matrix3d;
using Vector3 = Eigen::Vector3d;

// The prescribed motion at one time: every link's pose and joint twist in the head frame, and the
// parts of 𝕀 and b (body; added mass per group at c_m = 1).
struct Sample {
  std::array<double, kLinks> cos_phi{}, sin_phi{}, px{}, py{};
  std::array<std::array<double, 3>, kLinks> eta{};
  Matrix3 inertia_body = Matrix3::Zero();
  Vector3 momentum_body = Vector3::Zero();
  std::array<Matrix3, kGroups> inertia_added{};
  std::array<Vector3, kGroups> momentum_added{};
};

struct Schedule {
  int steps = 0;
  double omega_rad_s = 0.0, amplitude_rad = 0.0;
  double period_s = 0.0, step_s = 0.0;
  std::vector<Sample> samples;              // at t = k·step/2, k = 0 … 2·steps
  std::vector<double> cos_wt, sin_wt;       // at the steps t_k, k = 0 … steps − 1
};

inline Matrix3 link_map(const Sample& g, int i) {  // A_i
  const double c = g.cos_phi[i], s = g.sin_phi[i], px = g.px[i], py = g.py[i];
  Matrix3 A;
  A << c, s, -c * py + s * px, -s, c, s * py + c * px, 0.0, 0.0, 1.0;
  return A;
}

inline Matrix3 body_inertia(const Body& b, int i) {
  const double m = b.mass[i], c = b.com[i];
  Matrix3 M;
  M << m, 0.0, 0.0, 0.0, m, m * c, 0.0, m * c, b.inertia[i] + m * c * c;
  return M;
}

inline Matrix3 unit_added_inertia(const Body& b, int i) {  // Â_i
  const double l = b.length[i], a = b.rho * kPi * 0.25 * b.depth[i] * b.depth[i];
  Matrix3 M;
  M << b.axial_added_mass_ratio * a * l, 0.0, 0.0, 0.0, a * l, a * l * l / 2.0, 0.0, a * l * l / 2.0, a * l * l * l / 3.0;
  return M;
}

// The prescribed motion at time t for θ(t) = amplitude sin(ω t).
inline Sample make_sample(const Body& b, double amplitude_rad, double omega_rad_s, double t_s) {
  Sample g;
  const double theta = amplitude_rad * std::sin(omega_rad_s * t_s);
  const double theta_dot = amplitude_rad * omega_rad_s * std::cos(omega_rad_s * t_s);
  double phi = 0.0, phi_dot = 0.0, x = 0.0, y = 0.0, xd = 0.0, yd = 0.0;
  for (int i = 0; i < kLinks; ++i) {
    if (i > 0) {
      const double l = b.length[i - 1], c = std::cos(phi), s = std::sin(phi);
      x += l * c;
      y += l * s;
      xd += -l * phi_dot * s;
      yd += l * phi_dot * c;
      phi += b.joint_weight[i - 1] * theta;
      phi_dot += b.joint_weight[i - 1] * theta_dot;
    }
    const double c = std::cos(phi), s = std::sin(phi);
    g.cos_phi[i] = c;
    g.sin_phi[i] = s;
    g.px[i] = x;
    g.py[i] = y;
    g.eta[i] = {c * xd + s * yd, -s * xd + c * yd, phi_dot};
  }
  for (auto& m : g.inertia_added) m.setZero();
  for (auto& v : g.momentum_added) v.setZero();
  for (int i = 0; i < kLinks; ++i) {
    const Matrix3 A = link_map(g, i);
    const Vector3 eta(g.eta[i][0], g.eta[i][1], g.eta[i][2]);
    const Matrix3 M = body_inertia(b, i), Ma = unit_added_inertia(b, i);
    g.inertia_body += A.transpose() * M * A;
    g.momentum_body += A.transpose() * M * eta;
    g.inertia_added[b.group[i]] += A.transpose() * Ma * A;
    g.momentum_added[b.group[i]] += A.transpose() * Ma * eta;
  }
  return g;
}

inline Schedule make_schedule(const Body& b, double amplitude_rad, double omega_rad_s, int steps) {
  Schedule s;
  s.steps = steps;
  s.omega_rad_s = omega_rad_s;
  s.amplitude_rad = amplitude_rad;
  s.period_s = 2.0 * kPi / omega_rad_s;
  s.step_s = s.period_s / steps;
  s.samples.reserve(2 * steps + 1);
  for (int k = 0; k <= 2 * steps; ++k) s.samples.push_back(make_sample(b, amplitude_rad, omega_rad_s, 0.5 * k * s.step_s));
  for (int k = 0; k < steps; ++k) {
    s.cos_wt.push_back(std::cos(2.0 * kPi * k / steps));
    s.sin_wt.push_back(std::sin(2.0 * kPi * k / steps));
  }
  return s;
}

// Hydrodynamic coefficients per group (the `swimmer` model's parameters).
template <typename T>
struct Coefficients {
  std::array<T, kGroups> c_m, c_d, c_f;
};

template <typename T>
Coefficients<T> coefficients_from(const T* p) {  // the model's parameter order
  Coefficients<T> c;
  for (int g = 0; g < kGroups; ++g) {
    c.c_m[g] = p[g];
    c.c_d[g] = p[kGroups + g];
    c.c_f[g] = p[2 * kGroups + g];
  }
  return c;
}

// Solves 𝕀 V0 = π − b for the head's twist at sample g (𝕀 symmetric positive definite: adjugate).
template <typename T, typename S>
void head_twist(const Sample& g, const Coefficients<T>& c, const S* pi, S* V0) {
  T I[3][3];
  S rhs[3];
  for (int a = 0; a < 3; ++a) {
    rhs[a] = pi[a] - g.momentum_body(a);
    for (int k = 0; k < 3; ++k) I[a][k] = T(g.inertia_body(a, k));
  }
  for (int grp = 0; grp < kGroups; ++grp) {
    for (int a = 0; a < 3; ++a) {
      rhs[a] -= c.c_m[grp] * g.momentum_added[grp](a);
      for (int k = 0; k < 3; ++k) I[a][k] += c.c_m[grp] * g.inertia_added[grp](a, k);
    }
  }
  const T c00 = I[1][1] * I[2][2] - I[1][2] * I[2][1];
  const T c01 = I[1][2] * I[2][0] - I[1][0] * I[2][2];
  const T c02 = I[1][0] * I[2][1] - I[1][1] * I[2][0];
  const T c11 = I[0][0] * I[2][2] - I[0][2] * I[2][0];
  const T c12 = I[0][1] * I[2][0] - I[0][0] * I[2][1];
  const T c22 = I[0][0] * I[1][1] - I[0][1] * I[1][0];
  const T det = I[0][0] * c00 + I[0][1] * c01 + I[0][2] * c02;
  // adj is symmetric for symmetric 𝕀: adj_10 = c01, adj_20 = c02, adj_21 = c12
  V0[0] = (c00 * rhs[0] + c01 * rhs[1] + c02 * rhs[2]) / det;
  V0[1] = (c01 * rhs[0] + c11 * rhs[1] + c12 * rhs[2]) / det;
  V0[2] = (c02 * rhs[0] + c12 * rhs[1] + c22 * rhs[2]) / det;
}

// Gauss–Legendre nodes and weights on [−1, 1], 4 points.
inline constexpr double kGaussNode[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                         0.8611363115940526};
inline constexpr double kGaussWeight[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                           0.3478548451374538};

// The viscous wrench (F_x, F_y, N) on the head frame (N about the nose) at sample g with the head
// moving at V0 (its own frame).
template <typename T, typename S>
void viscous_wrench(const Body& b, const Sample& g, const Coefficients<T>& c, const S* V0, S* F) {
  using std::abs;
  F[0] = F[1] = F[2] = S(0.0);
  for (int i = 0; i < kLinks; ++i) {
    const double cp = g.cos_phi[i], sp = g.sin_phi[i], px = g.px[i], py = g.py[i];
    const S ua = V0[0] - V0[2] * py, va = V0[1] + V0[2] * px;
    const S u = cp * ua + sp * va + g.eta[i][0];
    const S v = -sp * ua + cp * va + g.eta[i][1];
    const S r = V0[2] + g.eta[i][2];
    const int grp = b.group[i];
    const double half_l = 0.5 * b.length[i];
    S lateral(0.0), moment(0.0);
    for (int q = 0; q < 4; ++q) {
      const double s = half_l * (1.0 + kGaussNode[q]);
      const S vs = v + r * s;
      const S f = kGaussWeight[q] * half_l * abs(vs) * vs;
      lateral += f;
      moment += s * f;
    }
    const T kd = -0.5 * b.rho * b.depth[i] * c.c_d[grp];
    const S fy = kd * lateral, m = kd * moment;
    const S fx = (-0.5 * b.rho * b.friction_area[i]) * c.c_f[grp] * abs(u) * u;
    const S fhx = cp * fx - sp * fy, fhy = sp * fx + cp * fy;
    F[0] += fhx;
    F[1] += fhy;
    F[2] += m + px * fhy - py * fhx;
  }
}

// Time derivative of the state y = (P_x, P_y, L, x, y, ψ) at sample g.
template <typename T, typename S>
void derivative(const Body& b, const Sample& g, const Coefficients<T>& c, const S* y, S* dy) {
  using std::cos;
  using std::sin;
  S V0[3], F[3];
  head_twist(g, c, y, V0);
  viscous_wrench(b, g, c, static_cast<const S*>(V0), F);
  dy[0] = F[0] + V0[2] * y[1];
  dy[1] = F[1] - V0[2] * y[0];
  dy[2] = F[2] - (V0[0] * y[1] - V0[1] * y[0]);
  const S cpsi = cos(y[5]), spsi = sin(y[5]);
  dy[3] = cpsi * V0[0] - spsi * V0[1];
  dy[4] = spsi * V0[0] + cpsi * V0[1];
  dy[5] = V0[2];
}

// The loads on a tether that holds the head still while the tail beats (a thrust-stand test): with
// V0 = 0 the tether supplies Ṗ − F_viscous, Ṗ = ḃ(t) (the prescribed motion's momentum, added mass
// included). Over one period (there is no mean forward pull to report: added-mass forces average to
// zero, and the viscous ones do too for a time-reversible gait such as θ = k sin wt, every force here
// being odd in the velocities):
//   side_force  first-harmonic amplitude of the tether's lateral force [N]
//   moment      first-harmonic amplitude of the tether's yaw moment about the nose [N m]
// (first harmonics of ḃ from those of b: iω B₁; sums over the steps t_k, as for Outputs).
template <typename T>
struct TetherLoads {
  T side_force, moment;
};

template <typename T>
TetherLoads<T> tether_loads(const Body& b, const Schedule& sched, const Coefficients<T>& c) {
  using std::sqrt;
  const int n = sched.steps;
  const T zero(0.0);
  const T V0[3] = {zero, zero, zero};
  T side_c(0.0), side_s(0.0), moment_c(0.0), moment_s(0.0);
  for (int k = 0; k < n; ++k) {
    const Sample& g = sched.samples[2 * k];
    T F[3];
    viscous_wrench(b, g, c, V0, F);
    T momentum[2] = {T(g.momentum_body(1)), T(g.momentum_body(2))};
    for (int grp = 0; grp < kGroups; ++grp) {
      momentum[0] += c.c_m[grp] * g.momentum_added[grp](1);
      momentum[1] += c.c_m[grp] * g.momentum_added[grp](2);
    }
    // tether = ḃ − F: first harmonic of ḃ is iω times that of b; accumulate b and −F separately
    side_c += -F[1] * sched.cos_wt[k];
    side_s += -F[1] * sched.sin_wt[k];
    moment_c += -F[2] * sched.cos_wt[k];
    moment_s += -F[2] * sched.sin_wt[k];
    // iω (B_c cos + B_s sin)' = ω(−B_c sin + B_s cos): in (cos, sin) sums, b's cos part moves to sin
    side_c += sched.omega_rad_s * momentum[0] * sched.sin_wt[k];
    side_s += -sched.omega_rad_s * momentum[0] * sched.cos_wt[k];
    moment_c += sched.omega_rad_s * momentum[1] * sched.sin_wt[k];
    moment_s += -sched.omega_rad_s * momentum[1] * sched.cos_wt[k];
  }
  TetherLoads<T> out;
  out.side_force = (2.0 / n) * sqrt(side_c * side_c + side_s * side_s);
  out.moment = (2.0 / n) * sqrt(moment_c * moment_c + moment_s * moment_s);
  return out;
}

template <typename S>
struct Outputs {
  S speed, yaw, sway, net_rotation;
};

// One period of RK4 from momentum pi0 and the head at the origin with ψ = 0: the momentum at its
// end, and the outputs over it. `states`, when given, receives y at every step (steps + 1 rows).
// False when a value is not finite.
template <typename T, typename S>
bool integrate_period(const Body& b, const Schedule& sched, const Coefficients<T>& c, const S* pi0, S* piT,
                      Outputs<S>* out, std::vector<std::array<S, 6>>* states = nullptr,
                      const S* pose0 = nullptr) {
  using std::atan2;
  using std::cos;
  using std::isfinite;
  using std::sin;
  using std::sqrt;
  const int n = sched.steps;
  const double h = sched.step_s;
  S y[6] = {pi0[0], pi0[1], pi0[2], S(0.0), S(0.0), S(0.0)};
  if (pose0) {
    for (int k = 0; k < 3; ++k) y[3 + k] = pose0[k];
  }
  std::vector<std::array<S, 3>> pose;
  if (out) pose.reserve(n + 1);
  if (states) states->clear();
  S k1[6], k2[6], k3[6], k4[6], tmp[6];
  for (int step = 0; step < n; ++step) {
    if (out) pose.push_back({y[3], y[4], y[5]});
    if (states) states->push_back({y[0], y[1], y[2], y[3], y[4], y[5]});
    const Sample& g0 = sched.samples[2 * step];
    const Sample& g1 = sched.samples[2 * step + 1];
    const Sample& g2 = sched.samples[2 * step + 2];
    derivative(b, g0, c, y, k1);
    for (int k = 0; k < 6; ++k) tmp[k] = y[k] + (0.5 * h) * k1[k];
    derivative(b, g1, c, tmp, k2);
    for (int k = 0; k < 6; ++k) tmp[k] = y[k] + (0.5 * h) * k2[k];
    derivative(b, g1, c, tmp, k3);
    for (int k = 0; k < 6; ++k) tmp[k] = y[k] + h * k3[k];
    derivative(b, g2, c, tmp, k4);
    for (int k = 0; k < 6; ++k) y[k] += (h / 6.0) * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
  }
  if (states) states->push_back({y[0], y[1], y[2], y[3], y[4], y[5]});
  for (int k = 0; k < 3; ++k) piT[k] = y[k];
  for (int k = 0; k < 6; ++k) {
    if (!isfinite(scalar_value(y[k]))) return false;
  }
  if (!out) return true;
  // Outputs of the period (header comment).
  S mean_psi(0.0);
  for (const auto& q : pose) mean_psi += q[2];
  mean_psi /= double(n);
  const S turn = y[5] - pose[0][2];
  const S hx = cos(mean_psi), hy = sin(mean_psi);
  out->speed = -((y[3] - pose[0][0]) * hx + (y[4] - pose[0][1]) * hy) / sched.period_s;
  out->net_rotation = turn;
  const double c0 = b.com[0];
  const auto com_lateral = [&](const S& x, const S& yy, const S& psi) {
    return -(x + c0 * cos(psi)) * hy + (yy + c0 * sin(psi)) * hx;
  };
  const S lateral0 = com_lateral(pose[0][0], pose[0][1], pose[0][2]);
  const S lateral_drift = com_lateral(y[3], y[4], y[5]) - lateral0;
  S yaw_c(0.0), yaw_s(0.0), sway_c(0.0), sway_s(0.0);
  for (int k = 0; k < n; ++k) {
    const double frac = double(k) / n;
    const S psi = pose[k][2] - pose[0][2] - turn * frac;
    const S lat = com_lateral(pose[k][0], pose[k][1], pose[k][2]) - lateral0 - lateral_drift * frac;
    yaw_c += psi * sched.cos_wt[k];
    yaw_s += psi * sched.sin_wt[k];
    sway_c += lat * sched.cos_wt[k];
    sway_s += lat * sched.sin_wt[k];
  }
  out->yaw = (2.0 / n) * sqrt(yaw_c * yaw_c + yaw_s * yaw_s);
  out->sway = (2.0 / n) * sqrt(sway_c * sway_c + sway_s * sway_s);
  return true;
}

// World momentum of body and fluid from the link velocities (for checks, not for the equations):
// (P_x, P_y) and the angular momentum about the world origin.
inline std::array<double, 3> world_momentum(const Body& b, const Sample& g, const Coefficients<double>& c,
                                            const double* y) {
  double V0[3];
  head_twist(g, c, y, V0);
  const double cpsi = std::cos(y[5]), spsi = std::sin(y[5]);
  std::array<double, 3> h = {0.0, 0.0, 0.0};
  for (int i = 0; i < kLinks; ++i) {
    const Vector3 V = link_map(g, i) * Vector3(V0[0], V0[1], V0[2]) + Vector3(g.eta[i][0], g.eta[i][1], g.eta[i][2]);
    const Vector3 mom = (body_inertia(b, i) + c.c_m[b.group[i]] * unit_added_inertia(b, i)) * V;
    const double ca = cpsi * g.cos_phi[i] - spsi * g.sin_phi[i], sa = spsi * g.cos_phi[i] + cpsi * g.sin_phi[i];
    const double Px = ca * mom(0) - sa * mom(1), Py = sa * mom(0) + ca * mom(1);
    const double rx = y[3] + cpsi * g.px[i] - spsi * g.py[i], ry = y[4] + spsi * g.px[i] + cpsi * g.py[i];
    h[0] += Px;
    h[1] += Py;
    h[2] += mom(2) + rx * Py - ry * Px;
  }
  return h;
}

}  // namespace fitbench::models::swimmer
