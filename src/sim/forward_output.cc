#include "fitbench/constants.h"
#include "fitbench/sim/forward.h"

#include <algorithm>
#include <cmath>

#include "fitbench/errors.h"
#include "fitbench/models/bode.h"
#include "fitbench/models/ipmc.h"
#include "fitbench/models/ipmc_fin.h"
#include "forward_text.h"

namespace fitbench::sim::forward {

namespace {

using detail::number;

constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace

std::vector<double> unwrap_phase(const std::vector<double>& raw) {
  std::vector<double> out;
  out.reserve(raw.size());
  for (std::size_t k = 0; k < raw.size(); ++k) {
    out.push_back(k == 0 ? models::bode::wrap_phase(raw[0])
                         : out.back() + models::bode::wrap_phase(raw[k] - raw[k - 1]));
  }
  return out;
}

std::vector<double> frequency_range(double lo, double hi, int n, bool logarithmic) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo > 0.0) || !(hi > lo)) {
    throw InputError("--range", "need 0 < LO < HI [Hz], finite; got " + number(lo) + " " + number(hi));
  }
  if (n < 2) throw InputError("--points", "need at least 2 points for --range, got " + std::to_string(n));
  std::vector<double> f(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1);
    f[static_cast<std::size_t>(i)] = logarithmic ? lo * std::pow(hi / lo, t) : lo + (hi - lo) * t;
  }
  f.front() = lo;
  f.back() = hi;
  return f;
}

void check_frequencies(const std::vector<double>& f, const std::string& where) {
  if (f.empty()) throw InputError(where, "no frequencies given");
  for (std::size_t k = 0; k < f.size(); ++k) {
    if (!std::isfinite(f[k]) || !(f[k] > 0.0)) throw InputError(where, "frequencies must be finite and > 0 [Hz], got " + number(f[k]));
    if (k > 0 && !(f[k] > f[k - 1])) {
      throw InputError(where, "frequencies must be strictly increasing (the phase is unwrapped along them); got " +
                                  number(f[k - 1], 10) + " then " + number(f[k], 10));
    }
  }
}

namespace {

std::vector<std::string> column_names(Quantity q) {
  switch (q) {
    case Quantity::kBode:
      return {"f_Hz", "mag_m_per_V", "mag_dB_re_1m_per_V", "phase_deg", "slope_mag_rad_per_V", "slope_phase_deg"};
    case Quantity::kSpeed:
      return {"f_Hz", "U_m_per_s"};
    case Quantity::kEfficiency:
      return {"f_Hz", "U_m_per_s", "thrust_N", "power_W", "efficiency_1"};
  }
  return {};
}

// Columns in degrees of phase, whose differences are wrapped.
bool is_phase_column(Quantity q, std::size_t c) { return q == Quantity::kBode && (c == 3 || c == 5); }

}  // namespace

std::string csv_header(Quantity q, bool with_sigma) {
  std::string out;
  for (const std::string& name : column_names(q)) {
    out += (out.empty() ? "" : ",") + name;
    if (with_sigma && name != "f_Hz") out += "," + name + "_sigma";
  }
  return out;
}

std::vector<std::vector<double>> predict_table(const TailModel& tail, const std::vector<double>& f,
                                               const PredictOptions& o) {
  check_frequencies(f, "--frequency");
  std::vector<std::vector<double>> rows;
  if (o.quantity == Quantity::kBode) {
    std::vector<TipPhasors> r;
    std::vector<double> raw_h, raw_hd;
    for (double fk : f) {
      r.push_back(tail.response(fk));
      raw_h.push_back(std::arg(r.back().H));
      raw_hd.push_back(std::arg(r.back().H_d));
    }
    const std::vector<double> ph = unwrap_phase(raw_h), phd = unwrap_phase(raw_hd);
    for (std::size_t k = 0; k < f.size(); ++k) {
      const double mag = std::abs(r[k].H);
      rows.push_back({f[k], mag, 20.0 * std::log10(mag), ph[k] * kRadToDeg, std::abs(r[k].H_d), phd[k] * kRadToDeg});
    }
    return rows;
  }
  if (!o.drag) {
    throw InputError("--drag", "the body drag is needed for the speed and the efficiency: give --drag DRAG.json (a fit of "
                               "model drag) or --C_D, --S [m^2] and --rho [kg/m^3]");
  }
  const BodyDrag& drag = *o.drag;
  if (const auto rho_tail = tail.fluid_density()) {
    if (std::abs(*rho_tail - drag.rho_kg_m3) > 1e-9 * std::max(*rho_tail, drag.rho_kg_m3)) {
      throw InputError(tail.source() + ": constants.rho",
                       "the tail was fitted in a fluid of density " + number(*rho_tail, 10) +
                           " kg/m^3, the body drag says " + number(drag.rho_kg_m3, 10) +
                           " kg/m^3: the fish swims in one fluid; give a consistent --rho or drag fit");
    }
  }
  if (!std::isfinite(o.beta) || !(o.beta > 0.0)) throw InputError("--beta", "must be finite and > 0, got " + number(o.beta));
  const double m = virtual_mass_per_length(tail.tail_width_m(), drag.rho_kg_m3, o.beta);
  for (double fk : f) {
    const TipAverages a = tip_averages(tip_harmonics(tail, o.drive, fk), fk);
    const Swimming s = self_propelled(a, m, drag);
    if (o.quantity == Quantity::kSpeed) {
      rows.push_back({fk, s.U_m_s});
    } else {
      rows.push_back({fk, s.U_m_s, s.thrust_N, s.power_W, s.efficiency});
    }
  }
  return rows;
}

PredictionJacobian prediction_jacobian(const TailModel& tail, const std::vector<double>& f, const PredictOptions& o) {
  if (tail.free_names().empty()) {
    throw InputError(tail.source() + ": covariance.available",
                     "no covariance of the fitted parameters, so no uncertainty of the prediction (" +
                         tail.covariance_message() + "); drop --sigma, or refit so that the covariance is available");
  }
  const auto base = predict_table(tail, f, o);
  const auto k = static_cast<Eigen::Index>(tail.free_names().size());
  const auto n = static_cast<Eigen::Index>(base.size());
  const std::size_t columns = base.empty() ? 0 : base.front().size();
  PredictionJacobian out{tail.free_names(), tail.covariance(), std::vector<Eigen::MatrixXd>(columns, Eigen::MatrixXd::Zero(n, k))};
  const models::ModelSpec spec = tail.model() == "ipmc" ? models::Ipmc::spec() : models::IpmcFin::spec();
  for (Eigen::Index j = 0; j < k; ++j) {
    const std::string& name = tail.free_names()[static_cast<std::size_t>(j)];
    const double se = std::sqrt(tail.covariance()(j, j));
    if (!(se > 0.0)) continue;  // a parameter known exactly contributes nothing
    const double h = 1e-3 * se;
    std::size_t index = 0;
    while (spec.parameters[index].name != name) ++index;
    const double p = tail.parameters()[index];
    const auto up = predict_table(tail.with_parameter(name, p + h), f, o);
    const auto down = predict_table(tail.with_parameter(name, p - h), f, o);
    for (std::size_t c = 1; c < columns; ++c) {
      for (Eigen::Index i = 0; i < n; ++i) {
        double d = up[static_cast<std::size_t>(i)][c] - down[static_cast<std::size_t>(i)][c];
        if (is_phase_column(o.quantity, c)) d = std::remainder(d, 360.0);
        out.columns[c](i, j) = d / (2.0 * h);
      }
    }
  }
  return out;
}

std::vector<std::vector<double>> predict_sigma(const TailModel& tail, const std::vector<double>& f,
                                               const PredictOptions& o) {
  const PredictionJacobian J = prediction_jacobian(tail, f, o);
  std::vector<std::vector<double>> sigma(f.size(), std::vector<double>(J.columns.size(), 0.0));
  for (std::size_t c = 1; c < J.columns.size(); ++c) {
    const Eigen::MatrixXd JC = J.columns[c] * J.covariance;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const auto r = static_cast<Eigen::Index>(i);
      sigma[i][c] = std::sqrt(std::max(0.0, JC.row(r).dot(J.columns[c].row(r))));
    }
  }
  return sigma;
}

std::string predict_csv(const TailModel& tail, const std::vector<double>& f, const PredictOptions& o) {
  const auto rows = predict_table(tail, f, o);
  const auto sigma = o.with_sigma ? predict_sigma(tail, f, o) : std::vector<std::vector<double>>{};
  const auto cell = [](double v) { return number(v == 0.0 ? 0.0 : v, 12); };
  std::string out = csv_header(o.quantity, o.with_sigma) + "\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t c = 0; c < rows[i].size(); ++c) {
      out += (c ? "," : "") + cell(rows[i][c]);
      if (o.with_sigma && c > 0) out += "," + cell(sigma[i][c]);
    }
    out += "\n";
  }
  return out;
}

}  // namespace fitbench::sim::forward
