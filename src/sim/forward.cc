#include "fitbench/constants.h"
#include "fitbench/sim/forward.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <sstream>
#include <system_error>
#include <filesystem>
#include <variant>

#include "fitbench/core/fit.h"
#include "fitbench/errors.h"
#include "fitbench/json_read.h"
#include "fitbench/models/bode.h"
#include "fitbench/models/ipmc.h"
#include "fitbench/models/ipmc_fin.h"

namespace fitbench::sim::forward {

namespace {

using nlohmann::json;

constexpr double kTwoPi = 2.0 * kPi;
constexpr double kRadToDeg = 180.0 / kPi;

std::string number(double v, int digits = 6) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string list_names(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// A fit's value as its JSON shows it: a non-finite number is null there.
std::string json_number_text(double v) { return std::isfinite(v) ? number(v) : "null"; }

// Every name in `present` (the fit's parameters or constants, the object `group` of its JSON) must
// be one of `names`: a fit of another model's parameters, or a typo, must not be taken for this one.
void refuse_unknown_entries(const std::vector<std::string>& present, const std::string& source, const std::string& group,
                            const std::string& what, const std::string& model, const std::vector<std::string>& names) {
  for (const std::string& name : present) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      throw InputError(source + ": " + group + "." + name,
                       "not " + what + " of model " + model + " (its " + group + ": " + list_names(names) + ")");
    }
  }
}

void check_status(const core::FitResult& fit, const std::string& source, bool allow_unconverged) {
  if (fit.status != core::FitStatus::kConverged && !allow_unconverged) {
    throw InputError(source + ": status", std::string("the fit is '") + core::to_string(fit.status) +
                                              "', not 'converged': its values are not a minimum of the fit; refit, or "
                                              "pass --allow-unconverged to use them anyway");
  }
}

// A parameter's or a constant's SI value and unit, as the fit holds it.
struct Entry {
  double value;
  std::string unit;
};

std::optional<Entry> parameter_entry(const core::FitResult& fit, const std::string& name) {
  for (const auto& e : fit.parameters) {
    if (e.parameter.name == name) return Entry{e.parameter.value, e.parameter.unit};
  }
  return std::nullopt;
}

std::optional<Entry> constant_entry(const core::FitResult& fit, const std::string& name) {
  const auto it = fit.constants.find(name);
  if (it == fit.constants.end()) return std::nullopt;
  return Entry{it->second.value, it->second.unit};
}

// `<group>.<name>` of the fit (`entry`): a finite value whose unit is si_unit. Returns nullopt when
// the entry is absent (and !required).
std::optional<double> entry_value(const std::optional<Entry>& entry, const std::string& source, const std::string& group,
                                  const std::string& name, const std::string& si_unit, bool required,
                                  const std::string& description) {
  const std::string field = group + "." + name;
  if (!entry) {
    if (!required) return std::nullopt;
    throw InputError(source + ": " + field, "missing: " + description + " [" + si_unit + "]");
  }
  if (!std::isfinite(entry->value)) {
    throw InputError(source + ": " + field + ".value",
                     "must be a finite number [" + si_unit + "], got " + json_number_text(entry->value));
  }
  if (entry->unit != si_unit) {
    throw InputError(source + ": " + field + ".unit",
                     "must be \"" + si_unit + "\" (the model's SI unit), got " + json_read::shown(json(entry->unit)));
  }
  return entry->value;
}

template <typename Row>
TipPhasors phasors_of(const Row& row, const std::vector<double>& p, double f_hz) {
  const auto r = row.response(p.data(), f_hz);
  return {{r.w_per_V.re, r.w_per_V.im}, {r.slope_per_V.re, r.slope_per_V.im}};
}

// The fit's covariance (covariance.parameters and covariance.covariance of its JSON), when
// covariance.available is true: names of model parameters, a square matrix of their size of finite
// numbers with a non-negative diagonal. Anything else is an InputError naming the field; unavailable
// leaves `names` empty and says why in `message`.
void read_covariance(const core::FitResult& fit, const std::string& source, const models::ModelSpec& spec,
                     std::vector<std::string>& names, Eigen::MatrixXd& matrix, std::string& message) {
  if (!fit.covariance_available) {
    message = "covariance.available is not true" + (fit.covariance_message.empty() ? "" : ": " + fit.covariance_message);
    return;
  }
  for (const std::string& n : fit.free_names) {
    const bool known = std::any_of(spec.parameters.begin(), spec.parameters.end(),
                                   [&](const models::ParameterSpec& ps) { return ps.name == n; });
    if (!known) throw InputError(source + ": covariance.parameters", json_read::shown(json(n)) + " is not a parameter of the model");
    names.push_back(n);
  }
  const auto k = static_cast<Eigen::Index>(names.size());
  const std::string field = source + ": covariance.covariance";
  if (fit.covariance.rows() != k || fit.covariance.cols() != k) {
    throw InputError(field, "must be a " + std::to_string(k) + " x " + std::to_string(k) +
                                " matrix (one row per name in covariance.parameters)");
  }
  for (Eigen::Index a = 0; a < k; ++a) {
    for (Eigen::Index b = 0; b < k; ++b) {
      if (!std::isfinite(fit.covariance(a, b))) {
        throw InputError(field, "entry (" + std::to_string(a) + ", " + std::to_string(b) + ") is not a finite number");
      }
    }
    if (fit.covariance(a, a) < 0.0) throw InputError(field, "the variance of " + names[a] + " is negative");
  }
  matrix = fit.covariance;
  message.clear();
}

}  // namespace

std::vector<std::string> supported_models() { return {"ipmc", "ipmc_fin"}; }

struct TailModel::Impl {
  std::variant<models::Ipmc, models::IpmcFin> row;
};

TailModel::TailModel() = default;
TailModel::~TailModel() = default;
TailModel::TailModel(TailModel&&) noexcept = default;
TailModel& TailModel::operator=(TailModel&&) noexcept = default;
TailModel::TailModel(const TailModel& o)
    : model_(o.model_),
      source_(o.source_),
      parameters_(o.parameters_),
      constants_(o.constants_),
      not_identifiable_(o.not_identifiable_),
      free_names_(o.free_names_),
      covariance_(o.covariance_),
      covariance_message_(o.covariance_message_),
      impl_(o.impl_ ? std::make_unique<Impl>(*o.impl_) : nullptr) {}
TailModel& TailModel::operator=(const TailModel& o) {
  if (this != &o) *this = TailModel(o);
  return *this;
}

TailModel TailModel::read(const std::string& path, bool allow_unconverged) {
  return from_fit(core::read_fit_json(path), path, allow_unconverged);
}

TailModel TailModel::from_json(const json& fit, const std::string& source, bool allow_unconverged) {
  return from_fit(core::FitResult::from_json(fit, source), source, allow_unconverged);
}

TailModel TailModel::from_fit(const core::FitResult& fit, const std::string& source, bool allow_unconverged) {
  const std::string& model = fit.model;
  const auto supported = supported_models();
  if (std::find(supported.begin(), supported.end(), model) == supported.end()) {
    throw InputError(source + ": model", "'" + printable(model) + "' has no forward model in fitbench predict (supported models: " +
                                             list_names(supported) + ")");
  }
  check_status(fit, source, allow_unconverged);
  const models::ModelSpec spec = model == "ipmc" ? models::Ipmc::spec() : models::IpmcFin::spec();

  TailModel t;
  t.model_ = model;
  t.source_ = source;
  std::vector<std::string> parameter_names, constant_names, fitted, constants;
  for (const auto& ps : spec.parameters) parameter_names.push_back(ps.name);
  for (const auto& cs : spec.constants) constant_names.push_back(cs.name);
  for (const auto& e : fit.parameters) fitted.push_back(e.parameter.name);
  for (const auto& [name, c] : fit.constants) constants.push_back(name);
  refuse_unknown_entries(fitted, source, "parameters", "a parameter", model, parameter_names);
  refuse_unknown_entries(constants, source, "constants", "a constant", model, constant_names);
  for (const auto& ps : spec.parameters) {
    const double v = *entry_value(parameter_entry(fit, ps.name), source, "parameters", ps.name, ps.unit, true, ps.description);
    if (v < ps.lower || v > ps.upper) {
      throw InputError(source + ": parameters." + ps.name + ".value",
                       number(v) + " is outside the model's range [" + number(ps.lower) + ", " + number(ps.upper) + "]");
    }
    t.parameters_.push_back(v);
  }
  for (const auto& cs : spec.constants) {
    const auto v = entry_value(constant_entry(fit, cs.name), source, "constants", cs.name, cs.si_unit, cs.required, cs.description);
    if (!v) continue;
    if (cs.positive && !(*v > 0.0)) {
      throw InputError(source + ": constants." + cs.name + ".value", "must be > 0 [" + cs.si_unit + "], got " + number(*v));
    }
    t.constants_[cs.name] = *v;
  }
  t.not_identifiable_ = fit.not_identifiable;
  read_covariance(fit, source, spec, t.free_names_, t.covariance_, t.covariance_message_);

  // The model's own observation struct, built as its observation() builds a data row (which also
  // runs its checks: a source for mu_v, the fin geometry).
  models::Observations obs;
  obs.constants = t.constants_;
  obs.variables = {{"f", {1.0}}, {"component", {static_cast<double>(models::bode::kMagnitude)}}, {"H", {1.0}}};
  try {
    if (model == "ipmc") {
      t.impl_ = std::make_unique<Impl>(Impl{models::Ipmc::observation(obs, 0)});
    } else {
      t.impl_ = std::make_unique<Impl>(Impl{models::IpmcFin::observation(obs, 0)});
    }
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.where(), e.problem());
  }
  return t;
}

double TailModel::tail_width_m() const { return constants_.at(model_ == "ipmc" ? "W" : "b1"); }

std::optional<double> TailModel::fluid_density() const {
  const auto it = constants_.find("rho");
  return it == constants_.end() ? std::nullopt : std::optional<double>(it->second);
}

TailModel TailModel::with_parameter(const std::string& name, double value) const {
  const models::ModelSpec spec = model_ == "ipmc" ? models::Ipmc::spec() : models::IpmcFin::spec();
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    if (spec.parameters[k].name != name) continue;
    TailModel t(*this);
    t.parameters_[k] = value;
    return t;
  }
  assert(false && "with_parameter: not a parameter of the model");
  return *this;
}

TipPhasors TailModel::response(double f_hz) const {
  TipPhasors out;
  try {
    out = std::visit([&](const auto& row) { return phasors_of(row, parameters_, f_hz); }, impl_->row);
  } catch (const InputError& e) {
    throw InputError(source_ + ": " + e.where(), e.problem());
  }
  const bool finite = std::isfinite(out.H.real()) && std::isfinite(out.H.imag()) && std::isfinite(out.H_d.real()) &&
                      std::isfinite(out.H_d.imag());
  if (!finite) {
    throw InputError(source_, "the " + model_ + " response is not finite at " + number(f_hz, 10) +
                                  " Hz (check the parameters and constants)");
  }
  return out;
}

BodyDrag BodyDrag::read(const std::string& path, bool allow_unconverged) {
  return from_fit(core::read_fit_json(path), path, allow_unconverged);
}

BodyDrag BodyDrag::from_json(const json& fit, const std::string& source, bool allow_unconverged) {
  return from_fit(core::FitResult::from_json(fit, source), source, allow_unconverged);
}

BodyDrag BodyDrag::from_fit(const core::FitResult& fit, const std::string& source, bool allow_unconverged) {
  if (fit.model != "drag") {
    throw InputError(source + ": model", "'" + printable(fit.model) + "': the body drag is read from a fit of model 'drag'");
  }
  check_status(fit, source, allow_unconverged);
  BodyDrag d;
  d.C_D = *entry_value(parameter_entry(fit, "C_D"), source, "parameters", "C_D", "1", true, "drag coefficient");
  d.S_m2 = *entry_value(constant_entry(fit, "S"), source, "constants", "S", "m^2", true, "wetted surface area");
  d.rho_kg_m3 = *entry_value(constant_entry(fit, "rho"), source, "constants", "rho", "kg/m^3", true, "fluid density");
  if (!(d.C_D > 0.0)) throw InputError(source + ": parameters.C_D.value", "must be > 0, got " + number(d.C_D));
  if (!(d.S_m2 > 0.0)) throw InputError(source + ": constants.S.value", "must be > 0 [m^2], got " + number(d.S_m2));
  if (!(d.rho_kg_m3 > 0.0)) {
    throw InputError(source + ": constants.rho.value", "must be > 0 [kg/m^3], got " + number(d.rho_kg_m3));
  }
  return d;
}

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
