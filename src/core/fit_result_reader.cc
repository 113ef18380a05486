// The fit document's reader, FitResult::from_json and read_fit_json: the inverse of
// FitResult::to_json (fit_result.cc). Its rules are in core/fit.h.
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "fitbench/core/fit.h"
#include "fitbench/errors.h"
#include "fitbench/io/files.h"
#include "fitbench/json_read.h"
#include "fitbench/schema.h"

namespace fitbench::core {
namespace {

using json_read::Field;
using nlohmann::json;

constexpr const char* kRemedy = "schema/fit.schema.json describes the fit document (as fitbench fit -o writes it)";
constexpr double kInf = std::numeric_limits<double>::infinity();

// True for the top-level members to_json writes (those of a default result: it writes the same set).
bool written_by_to_json(const std::string& key) {
  static const json written = [] {
    const FitResult blank;
    return blank.to_json();
  }();
  return written.contains(key);
}

// `schema` and `schema_version` (schema.h): a fit document of a version this fitbench reads.
void check_kind(const Field& root) {
  const json& document = root.json();
  const std::string& source = root.document().source;
  const bool has_schema = document.contains("schema"), has_version = document.contains("schema_version");
  if (!has_schema && !has_version) return;  // written before the two fields existed: version 1
  if (!has_schema) {
    throw InputError(source + ": schema", "missing beside schema_version; a fit document has both (one written before "
                                          "fitbench stamped them has neither)");
  }
  const Field schema = root["schema"];
  const std::string kind = schema.string();
  if (kind == kRefineSchema) {
    throw InputError(schema.where(), "must be \"fit\", got \"refine\"; this is a refine document (fitbench refine -o), not "
                                     "a fit: its members final and baseline are the fits after and before refine, each a "
                                     "fit document of its own (e.g. jq .final " + source + " > final.json)");
  }
  if (kind != kFitSchema) {
    throw InputError(schema.where(), "must be \"fit\", got " + json_read::shown(schema.json()) +
                                         "; this is not a fit document (fitbench fit -o and fitbench run write those)");
  }
  if (!has_version) {
    throw InputError(source + ": schema_version", "missing beside schema; a fit document has both (one written before "
                                                  "fitbench stamped them has neither)");
  }
  const Field version = root["schema_version"];
  const int v = version.integer(1);
  if (v > kSchemaVersion) {
    const auto written_by = document.find("fitbench_version");
    throw InputError(version.where(),
                     "must be at most " + std::to_string(kSchemaVersion) + " (the newest fit layout this fitbench reads), got " +
                         std::to_string(v) + "; read it with a fitbench as new as the one that wrote it" +
                         (written_by != document.end() && written_by->is_string() && !written_by->get<std::string>().empty()
                              ? " (fitbench_version " + json_read::shown(*written_by) + ")"
                              : std::string()));
  }
}

FitStatus read_status(const Field& f) {
  const std::string s = f.string();
  for (const FitStatus status : {FitStatus::kConverged, FitStatus::kNotConverged, FitStatus::kFailed}) {
    if (s == to_string(status)) return status;
  }
  f.fail("must be \"converged\", \"not_converged\" or \"failed\"");
}

double non_negative(const Field& f) {
  const double v = f.number();
  if (!(v >= 0.0) || !std::isfinite(v)) f.fail("must be a finite number >= 0");
  return v;
}

FitOptions read_options(const Field& settings) {
  settings.object();
  FitOptions o;
  (void)settings["method"].string();  // prose that follows from linear_solver: to_json writes it anew
  const Field solver = settings["linear_solver"];
  o.linear_solver = solver.string();
  if (o.linear_solver != kLinearSolverAuto && o.linear_solver != kLinearSolverQr &&
      o.linear_solver != kLinearSolverCholesky) {
    solver.fail("must be \"auto\", \"qr\" or \"cholesky\"");
  }
  o.max_iterations = settings["max_iterations"].integer(1);
  o.function_tolerance = non_negative(settings["function_tolerance"]);
  o.gradient_tolerance = non_negative(settings["gradient_tolerance"]);
  o.parameter_tolerance = non_negative(settings["parameter_tolerance"]);
  const Field radius = settings["initial_trust_region_radius"];
  o.initial_trust_region_radius = radius.number();
  if (!(o.initial_trust_region_radius > 0.0) || !std::isfinite(o.initial_trust_region_radius)) {
    radius.fail("must be a finite number > 0");
  }
  o.max_restarts = settings["max_restarts"].integer(0);
  return o;
}

// The members of an object keyed by name (parameters, derived, constants, coefficients).
std::vector<std::pair<std::string, Field>> named_members(const Field& f) {
  const auto members = f.members();
  for (const auto& [name, value] : members) {
    if (name.empty()) f.fail("must not have a member with an empty name");
  }
  return members;
}

// ci95: null, or [low, high] (each a number or null).
void read_interval(const Field& f, ParameterEstimate& e) {
  if (f.json().is_null()) return;
  if (!f.json().is_array() || f.json().size() != 2) f.fail("must be null or [low, high]");
  const std::vector<Field> ends = f.elements();
  e.ci95_low = ends[0].number_or_nan();
  e.ci95_high = ends[1].number_or_nan();
}

// What a parameter and a noise coefficient share: value, stderr, ci95, unit, fixed, at_bound.
ParameterEstimate read_estimate(const std::string& name, const Field& f) {
  f.object();
  ParameterEstimate e;
  e.parameter.name = name;
  e.parameter.value = f["value"].number_or_nan();
  e.stderr_value = f["stderr"].optional_number();
  read_interval(f["ci95"], e);
  e.parameter.unit = f["unit"].string();
  e.parameter.fixed = f["fixed"].boolean();
  e.at_bound = f["at_bound"].boolean();
  return e;
}

ParameterEstimate read_parameter(const std::string& name, const Field& f) {
  ParameterEstimate e = read_estimate(name, f);
  if (f.has("identified")) e.identified = f["identified"].boolean();
  Parameter& p = e.parameter;
  p.initial = f["initial"].number_or_nan();
  p.initial_source = f["initial_source"].string();
  const double lower = f["min"].number_or_nan(), upper = f["max"].number_or_nan();
  p.lower = std::isnan(lower) ? -kInf : lower;  // null: unbounded
  p.upper = std::isnan(upper) ? kInf : upper;
  p.description = f["description"].string();
  return e;
}

// A square matrix of `k` rows of numbers or nulls (null: NaN).
Eigen::MatrixXd read_matrix(const Field& f, std::size_t k) {
  const std::string rule = "must be a " + std::to_string(k) + " x " + std::to_string(k) +
                           " matrix (one row per name in covariance.parameters)";
  if (!f.json().is_array() || f.json().size() != k) f.fail(rule);
  const auto n = static_cast<Eigen::Index>(k);
  Eigen::MatrixXd m(n, n);
  const std::vector<Field> rows = f.elements();
  for (Eigen::Index a = 0; a < n; ++a) {
    const Field& row = rows[static_cast<std::size_t>(a)];
    if (!row.json().is_array() || row.json().size() != k) row.fail("must be a row of " + std::to_string(k) + (k == 1 ? " number" : " numbers"));
    const std::vector<Field> entries = row.elements();
    for (Eigen::Index b = 0; b < n; ++b) m(a, b) = entries[static_cast<std::size_t>(b)].number_or_nan();
  }
  return m;
}

// A list of names (covariance.parameters, not_identifiable), each a parameter of the document.
std::vector<std::string> read_parameter_names(const Field& f, const FitResult& r, bool once) {
  std::vector<std::string> names;
  std::set<std::string> seen;
  f.array();
  for (const Field& e : f.elements()) {
    const std::string name = e.string();
    bool known = false;
    for (const auto& p : r.parameters) known = known || p.parameter.name == name;
    if (!known) e.fail("must name a parameter of the document (a member of parameters)");
    if (once && !seen.insert(name).second) e.fail("must not name a parameter twice");
    names.push_back(name);
  }
  return names;
}

void read_covariance(const Field& c, FitResult& r) {
  c.object();
  r.covariance_available = c["available"].boolean();
  r.free_names = read_parameter_names(c["parameters"], r, true);
  r.reciprocal_condition = c["reciprocal_condition"].number_or_nan();
  r.not_identifiable = read_parameter_names(c["not_identifiable"], r, false);
  r.covariance_message = c["message"].string();
  for (const char* member : {"covariance", "correlation"}) {
    const Field matrix = c[member];
    if (r.covariance_available) {
      (member == std::string("covariance") ? r.covariance : r.correlation) = read_matrix(matrix, r.free_names.size());
    } else if (!matrix.json().is_null()) {
      matrix.fail("must be null when covariance.available is false");
    }
  }
}

// A name of the identifiability block: one of the document's parameters.
std::string read_parameter_name(const Field& f, const FitResult& r) {
  const std::string name = f.string();
  for (const auto& p : r.parameters) {
    if (p.parameter.name == name) return name;
  }
  f.fail("must name a parameter of the document (a member of parameters)");
}

RankedExperiment read_experiment(const Field& f, const FitResult& r) {
  f.object();
  RankedExperiment x;
  x.name = f["name"].string();
  x.description = f["description"].string();
  x.rows = f["rows"].count();
  for (const Field& n : f["identifies"].elements()) x.identifies.push_back(read_parameter_name(n, r));
  x.log_det_gain = f["log_det_gain"].number_or_nan();
  x.identified_combinations_before = f["identified_combinations_before"].count();
  x.identified_combinations_after = f["identified_combinations_after"].count();
  x.identified_parameters_before = f["identified_parameters_before"].count();
  x.identified_parameters_after = f["identified_parameters_after"].count();
  x.worst_half_width_before = f["worst_half_width_before"].optional_number();
  x.worst_half_width_after = f["worst_half_width_after"].optional_number();
  return x;
}

// identifiability (core/identifiability.h); its prose (rule, summary) is written anew by to_json.
Identifiability read_identifiability(const Field& f, const FitResult& r) {
  f.object();
  Identifiability a;
  (void)f["rule"].string();
  (void)f["summary"].string();
  a.sigma_hat = f["sigma_hat"].number_or_nan();
  a.quantile = f["quantile"].number_or_nan();
  a.threshold = f["threshold"].number_or_nan();
  a.weak_threshold = f["weak_threshold"].number_or_nan();
  a.rank_tolerance = f["rank_tolerance"].number_or_nan();
  a.numerical_rank = f["numerical_rank"].count();
  for (const Field& n : f["scaled"].elements()) a.scaled.push_back(read_parameter_name(n, r));
  const Field singular_values = f["singular_values"];
  for (const Field& s : singular_values.elements()) a.singular_values.push_back(s.number_or_nan());
  if (!a.singular_values.empty() && a.singular_values.size() != a.scaled.size()) {
    singular_values.fail("must be empty or hold one value per name in identifiability.scaled");
  }
  if (a.numerical_rank > a.singular_values.size()) f["numerical_rank"].fail("must be at most the number of singular values");
  std::set<std::string> unidentified;
  for (const auto& [name, p] : named_members(f["parameters"])) {
    p.object();
    IdentifiedParameter e;
    e.name = read_parameter_name(Field(json(name), p.document(), p.path()), r);
    const Field scale = p["scale"];
    e.scale = scale.string();
    if (e.scale != "relative" && e.scale != "bounds" && e.scale != "none") scale.fail("must be \"relative\", \"bounds\" or \"none\"");
    e.size = p["size"].number_or_nan();
    e.half_width = p["half_width"].optional_number();
    e.identified = p["identified"].boolean();
    if (!e.identified) unidentified.insert(e.name);
    a.parameters.push_back(e);
  }
  const Field combinations = f["combinations"];
  for (const Field& c : combinations.elements()) {
    c.object();
    Combination k;
    const Field coefficients = c["coefficients"].object();
    if (coefficients.json().size() != a.scaled.size()) coefficients.fail("must have one member per name in identifiability.scaled");
    for (const std::string& name : a.scaled) k.coefficients.push_back(coefficients[name].number_or_nan());
    k.expression = c["expression"].string();
    k.singular_value = c["singular_value"].number_or_nan();
    k.value = c["value"].number_or_nan();
    k.stderr_value = c["stderr"].optional_number();
    k.half_width = c["half_width"].optional_number();
    k.identified = c["identified"].boolean();
    a.combinations.push_back(k);
  }
  if (a.combinations.size() != a.singular_values.size()) combinations.fail("must hold one combination per singular value");
  const Field count = f["identified_combinations"];
  if (count.count() != a.identified_combinations()) {
    count.fail("must be " + std::to_string(a.identified_combinations()) + " (the combinations marked identified)");
  }
  const Field not_identified = f["not_identified"];
  for (const Field& n : not_identified.elements()) a.not_identified.push_back(read_parameter_name(n, r));
  if (std::set<std::string>(a.not_identified.begin(), a.not_identified.end()) != unidentified) {
    not_identified.fail("must name exactly the members of identifiability.parameters whose identified is false");
  }
  for (const Field& n : f["held"].elements()) a.held.push_back(read_parameter_name(n, r));
  if (f.has("experiments")) {
    a.experiments_ranked = true;
    for (const Field& x : f["experiments"].elements()) a.experiments.push_back(read_experiment(x, r));
  }
  return a;
}

void read_metrics(const Field& m, FitResult& r) {
  m.object();
  FitMetrics& x = r.metrics;
  x.n = m["n"].count();
  x.k = m["k"].count();
  x.dof = m["dof"].count();
  x.ssr = m["ssr"].number_or_nan();
  x.chi2 = m["chi2"].number_or_nan();
  x.rmse = m["rmse"].number_or_nan();
  x.max_abs_error = m["max_abs_error"].number_or_nan();
  x.r2 = m["r2"].number_or_nan();
  x.reduced_chi2 = m["reduced_chi2"].number_or_nan();
  x.aic = m["aic"].number_or_nan();
  x.aicc = m["aicc"].number_or_nan();
  x.bic = m["bic"].number_or_nan();
  x.weighted = m["weighted"].boolean();
  r.output_variable = m["output"].string();
  r.output_unit = m["unit"].string();
  x.channels.clear();
  if (m.has("channels")) {  // written only for rows from several channels
    for (const Field& c : m["channels"].elements()) {
      c.object();
      FitMetrics::Channel k;
      k.name = c["name"].string();
      k.unit = c["unit"].string();
      k.n = c["n"].count();
      k.rmse = c["rmse"].number_or_nan();
      k.max_abs_error = c["max_abs_error"].number_or_nan();
      x.channels.push_back(k);
    }
  }
}

// The coefficients of an AR(p) (ar1..arp) or of ambient forcing (lambda), in that order.
std::vector<ParameterEstimate> read_coefficients(const Field& noise, bool ambient) {
  const Field coefficients = noise["coefficients"].object();
  std::vector<std::string> names;
  std::string which = "ambient forcing has the one coefficient lambda";
  if (ambient) {
    names = {"lambda"};
  } else {
    const std::size_t p = noise["order"].count();
    which = "AR(" + std::to_string(p) + ") has the coefficients ar1..ar" + std::to_string(p) + " (noise.order)";
    // One name at a time, so that a huge order costs no more than the document's own coefficients.
    for (std::size_t j = 1; j <= p; ++j) {
      names.push_back("ar" + std::to_string(j));
      if (!coefficients.has(names.back())) break;
    }
  }
  std::vector<ParameterEstimate> out;
  for (const std::string& name : names) {
    if (!coefficients.has(name)) {
      throw InputError(coefficients.where() + "." + name, "missing: " + which + "; " + std::string(kRemedy));
    }
    out.push_back(read_estimate(name, coefficients[name]));
  }
  for (const auto& [name, c] : coefficients.members()) {
    bool expected = false;
    for (const std::string& n : names) expected = expected || n == name;
    if (!expected) c.fail("is not a noise coefficient: " + which);
  }
  return out;
}

// noise: white (no Noise), ar or ambient_forcing.
std::optional<FitResult::Noise> read_noise(const Field& f) {
  f.object();
  const Field kind = f["model"];
  const std::string model = kind.string();
  (void)f["name"].string();  // follows from the model: checked against what to_json writes (check_repeats)
  if (model == "white") return std::nullopt;
  if (model != "ar" && model != "ambient_forcing") kind.fail("must be \"white\", \"ar\" or \"ambient_forcing\"");
  const bool ambient = model == "ambient_forcing";
  FitResult::Noise n;
  n.model.kind = ambient ? NoiseKind::kAmbientForcing : NoiseKind::kAutoregressive;
  n.coefficients = read_coefficients(f, ambient);
  for (const ParameterEstimate& c : n.coefficients) {
    if (ambient) {
      n.model.lambda = c.parameter.value;
    } else {
      n.model.ar.push_back(c.parameter.value);
    }
  }
  n.model.fixed = f["fixed"].boolean();
  n.model.source = f["source"].string();
  (void)f["equation"].string();  // prose: to_json writes it anew
  const Field sigma = f["innovation_sigma"].object();
  n.innovation_sigma = sigma["value"].number_or_nan();
  (void)sigma["unit"].string();
  n.innovation_sigma_known = sigma["known"].boolean();
  if (n.innovation_sigma_known) n.model.innovation_sigma = n.innovation_sigma;
  const Field rmse = f["innovation_rmse"].object();
  n.innovation_rmse = rmse["value"].number_or_nan();
  (void)rmse["unit"].string();
  const Field card = f["card_sigma"];
  if (!card.json().is_null()) {
    card.object();
    n.card_sigma = card["value"].number_or_nan();
    (void)card["unit"].string();
  }
  if (!ambient) {
    n.root_modulus = f["root_modulus"].number_or_nan();
    (void)f["stationary"].boolean();
    return n;
  }
  const Field q = f["q"].object();
  n.q = q["value"].optional_number();
  n.q_stderr = q["stderr"].optional_number();
  (void)q["unit"].string();
  (void)q["description"].string();
  const Field forced = f["forced_variance"].object();
  n.forced_variance = forced["value"].optional_number();
  (void)forced["unit"].string();
  (void)forced["description"].string();
  return n;
}

// The members the document repeats from others must be what to_json derives from those.
void check_repeats(const Field& root, const FitResult& r) {
  const json written = r.to_json();
  const auto agree = [](const Field& f, const json& expected, const std::string& why) {
    if (f.json() != expected) f.fail("must be " + json_read::shown(expected) + " (" + why + ")");
  };
  agree(root["fitbench_version"], written.at("fitbench_version"), "it repeats provenance.fitbench_version");
  const Field noise = root["noise"];
  const json& w = written.at("noise");
  agree(noise["name"], w.at("name"), r.noise && !r.noise->model.ambient() ? "the name of noise.model of order noise.order"
                                                                       : "the name of noise.model");
  if (!r.noise) return;
  const std::string unit_of_output = "the output's unit, metrics.unit";
  for (const char* member : {"innovation_sigma", "innovation_rmse", "card_sigma", "q", "forced_variance"}) {
    if (!w.contains(member) || w.at(member).is_null()) continue;
    agree(noise[member]["unit"], w.at(member).at("unit"),
          std::string(member) == "q" || std::string(member) == "forced_variance" ? "it follows from " + unit_of_output
                                                                                : unit_of_output);
  }
  for (const auto& [name, c] : noise["coefficients"].members()) {
    agree(c["unit"], w.at("coefficients").at(name).at("unit"), "noise coefficients are dimensionless");
  }
  if (!r.noise->model.ambient()) agree(noise["stationary"], w.at("stationary"), "noise.root_modulus < 1");
}

}  // namespace

FitResult FitResult::from_json(const json& document, const std::string& source) {
  const json_read::Document doc{source, kRemedy};
  const Field root(document, doc);
  root.object();
  check_kind(root);
  FitResult r;
  r.model = root["model"].string();
  if (r.model.empty()) root["model"].fail("must name the model fitted");
  r.title = root["title"].string();
  r.status = read_status(root["status"]);
  const Field solver = root["solver"].object();
  r.solver_message = solver["message"].string();
  r.iterations = solver["iterations"].integer(-1);
  r.residual_evaluations = solver["residual_evaluations"].integer(0);
  r.jacobian_evaluations = solver["jacobian_evaluations"].integer(0);
  r.options = read_options(solver["settings"]);
  for (const auto& [name, f] : named_members(root["parameters"])) r.parameters.push_back(read_parameter(name, f));
  read_covariance(root["covariance"], r);
  if (root.has("identifiability")) r.identifiability = read_identifiability(root["identifiability"], r);
  read_metrics(root["metrics"], r);
  for (const auto& [name, f] : named_members(root["derived"])) {
    f.object();
    DerivedEstimate d;
    d.name = name;
    d.value = f["value"].number_or_nan();
    d.stderr_value = f["stderr"].optional_number();
    d.unit = f["unit"].string();
    d.description = f["description"].string();
    r.derived.push_back(d);
  }
  for (const auto& [name, f] : named_members(root["constants"])) {
    f.object();
    r.constants[name] = {f["value"].number_or_nan(), f["unit"].string()};
  }
  r.noise = read_noise(root["noise"]);
  if (const Field d = root["diagnostics"]; !d.json().is_null()) {
    r.diagnostics = diagnostics::ResidualDiagnostics::from_json(d);
  }
  r.warnings = root["warnings"].strings();
  const Field provenance = root["provenance"].object();
  for (const char* member : {"fitbench_version", "dataset", "card"}) {
    if (provenance.has(member)) (void)provenance[member].string();
  }
  for (const char* member : {"rows_in_file", "channels"}) {
    if (provenance.has(member)) (void)provenance[member].count();
  }
  r.provenance = provenance.json();
  (void)root["fitbench_version"].string();
  for (auto it = document.begin(); it != document.end(); ++it) {
    if (!written_by_to_json(it.key()) && it.key() != "identifiability") r.extra[it.key()] = it.value();
  }
  check_repeats(root, r);
  return r;
}

FitResult read_fit_json(const std::string& path) {
  const io::InputFile file = io::read_input_file(path, "fit JSON", io::kMaxJsonFileBytes);
  return FitResult::from_json(io::parse_json(file.bytes, path, /*refuse_repeated_keys=*/true), path);
}

}  // namespace fitbench::core
