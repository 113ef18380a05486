#include "fitbench/constants.h"
#include "fitbench/sim/forward.h"

#include <cmath>
#include <complex>

#include "fitbench/errors.h"
#include "forward_text.h"

namespace fitbench::sim::forward {

namespace {

using detail::number;

constexpr double kTwoPi = 2.0 * kPi;

}  // namespace

std::vector<Harmonic> drive_harmonics(const Drive& drive) {
  if (!std::isfinite(drive.amplitude_V) || !(drive.amplitude_V > 0.0)) {
    throw InputError("--amplitude", "must be finite and > 0 [V], got " + number(drive.amplitude_V));
  }
  if (drive.wave == Wave::kSine) return {{1, drive.amplitude_V}};
  if (drive.harmonics < 1) throw InputError("--harmonics", "must be >= 1, got " + std::to_string(drive.harmonics));
  std::vector<Harmonic> h;
  for (int k = 0; k < drive.harmonics; ++k) {
    const int n = 2 * k + 1;
    h.push_back({n, 4.0 * drive.amplitude_V / (kPi * n)});
  }
  return h;
}

std::vector<TipHarmonic> tip_harmonics(const TailModel& tail, const Drive& drive, double f_hz) {
  std::vector<TipHarmonic> out;
  for (const Harmonic& h : drive_harmonics(drive)) out.push_back({h.n, h.amplitude_V, tail.response(h.n * f_hz)});
  return out;
}

TipAverages tip_averages(const std::vector<TipHarmonic>& harmonics, double f_hz) {
  const double omega = kTwoPi * f_hz;
  TipAverages a;
  for (const TipHarmonic& h : harmonics) {
    const std::complex<double> wdot = std::complex<double>(0.0, h.n * omega) * h.amplitude_V * h.phasors.H;
    const std::complex<double> wx = h.amplitude_V * h.phasors.H_d;
    a.wdot2 += 0.5 * std::norm(wdot);
    a.wx2 += 0.5 * std::norm(wx);
    a.wdot_wx += 0.5 * (wdot * std::conj(wx)).real();
  }
  return a;
}

double virtual_mass_per_length(double tail_width_m, double rho_kg_m3, double beta) {
  return kPi * tail_width_m * tail_width_m * rho_kg_m3 * beta / 4.0;
}

Swimming swimming_at_speed(const TipAverages& a, double m, double U) {
  Swimming s;
  s.U_m_s = U;
  s.thrust_N = 0.5 * m * (a.wdot2 - U * U * a.wx2);
  s.power_W = m * U * (a.wdot2 + U * a.wdot_wx);
  s.efficiency = s.power_W != 0.0 ? s.thrust_N * U / s.power_W : 0.0;
  return s;
}

double self_propelled_speed(const TipAverages& a, double m, const BodyDrag& drag) {
  return std::sqrt(m * a.wdot2 / (drag.C_D * drag.rho_kg_m3 * drag.S_m2 + m * a.wx2));
}

Swimming self_propelled(const TipAverages& a, double m, const BodyDrag& drag) {
  return swimming_at_speed(a, m, self_propelled_speed(a, m, drag));
}

double speed_eq51(double m, double A, double omega, double H, double Hd, const BodyDrag& drag) {
  return std::sqrt(m * A * A * omega * omega * H * H /
                   (2.0 * drag.C_D * drag.rho_kg_m3 * drag.S_m2 + m * A * A * Hd * Hd));
}

double speed_eq52(double m, double A, double omega, const std::vector<double>& H, const std::vector<double>& Hd,
                  const BodyDrag& drag) {
  double sum_h = 0.0, sum_hd = 0.0;
  for (std::size_t k = 0; k < H.size(); ++k) {
    const double n = 2.0 * k + 1.0;
    sum_h += H[k] * H[k];
    sum_hd += Hd[k] * Hd[k] / (n * n);
  }
  const double c = 8.0 * A * A / (kPi * kPi);
  return std::sqrt(m * c * omega * omega * sum_h / (drag.C_D * drag.rho_kg_m3 * drag.S_m2 + m * c * sum_hd));
}

}  // namespace fitbench::sim::forward
