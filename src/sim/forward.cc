#include "fitbench/sim/forward.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <variant>

#include "fitbench/core/fit.h"
#include "fitbench/errors.h"
#include "fitbench/json_read.h"
#include "fitbench/models/bode.h"
#include "fitbench/models/ipmc.h"
#include "fitbench/models/ipmc_fin.h"
#include "forward_text.h"

namespace fitbench::sim::forward {

namespace {

using nlohmann::json;
using detail::number;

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

}  // namespace fitbench::sim::forward
