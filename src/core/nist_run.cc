#include "fitbench/core/nist_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "fitbench/errors.h"
#include "fitbench/models/nist.h"

namespace fitbench::core {

double log_relative_error(double value, double certified) {
  if (!std::isfinite(value)) return 0.0;
  if (value == certified) return kMaxLre;
  const double error = certified != 0.0 ? std::abs(value - certified) / std::abs(certified) : std::abs(value);
  return std::clamp(-std::log10(error), 0.0, kMaxLre);
}

Dataset nist_dataset(const io::NistProblem& problem, const models::Model& model) {
  std::vector<std::string> inputs;
  for (const auto& v : model.spec.inputs) inputs.push_back(v.name);
  if (inputs != problem.predictors || problem.x.size() != problem.predictors.size()) {
    std::string want, got;
    for (const auto& n : inputs) want += " " + n;
    for (const auto& n : problem.predictors) got += " " + n;
    throw InputError(problem.path, "the NIST model " + model.spec.name + " needs the predictor columns" + want +
                                       ", the file has" + got);
  }
  Dataset ds;
  ds.card.path = problem.path;
  ds.card.data_path = problem.path;
  ds.card.model = model.spec.name;
  ds.card.title = "NIST StRD " + problem.name;
  ds.card.provenance = {{"source", "NIST Statistical Reference Datasets, nonlinear regression: " + problem.name}};
  ds.data.variables[model.spec.output.name] = problem.y;
  ds.data.units[model.spec.output.name] = "1";
  for (std::size_t j = 0; j < problem.predictors.size(); ++j) {
    ds.data.variables[problem.predictors[j]] = problem.x[j];
    ds.data.units[problem.predictors[j]] = "1";
  }
  ds.rows_in_file = problem.y.size();
  ds.line_numbers = problem.data_lines;
  return ds;
}

ParameterTable nist_parameter_table(const io::NistProblem& problem, const models::Model& model, int start) {
  if (start != 1 && start != 2) {
    throw InputError(problem.path, "NIST problems have starting values 1 and 2, not " + std::to_string(start));
  }
  if (problem.parameters.size() != model.num_parameters()) {
    throw InputError(problem.path, "the file has " + std::to_string(problem.parameters.size()) +
                                       " parameters, the NIST model " + model.spec.name + " has " +
                                       std::to_string(model.num_parameters()));
  }
  ParameterTable table;
  for (std::size_t k = 0; k < model.num_parameters(); ++k) {
    const auto& spec = model.spec.parameters[k];
    Parameter p;
    p.name = spec.name;
    p.unit = spec.unit;
    p.description = spec.description;
    p.initial = start == 1 ? problem.parameters[k].start1 : problem.parameters[k].start2;
    p.value = p.initial;
    p.lower = -std::numeric_limits<double>::infinity();
    p.upper = std::numeric_limits<double>::infinity();
    p.initial_source = "card";  // the problem file plays the card's part
    table.rows().push_back(p);
  }
  return table;
}

NistOutcome run_nist(const io::NistProblem& problem, int start, const FitOptions& options) {
  const models::Model* model = models::find_nist_model(problem.name);
  if (!model) throw InputError(problem.path, "no NIST model called '" + problem.name + "' (models/nist.h)");
  const Dataset ds = nist_dataset(problem, *model);
  const ParameterTable table = nist_parameter_table(problem, *model, start);

  NistOutcome out;
  out.name = problem.name;
  out.start = start;
  const auto t0 = std::chrono::steady_clock::now();
  out.result = fit(*model, ds, table, options);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Scoring: the certified values are read only from here on.
  out.status = out.result.status;
  out.evaluations = out.result.total_residual_evaluations + out.result.total_jacobian_evaluations;
  out.lre_params = kMaxLre;
  for (std::size_t k = 0; k < problem.parameters.size(); ++k) {
    const double value = out.result.parameters[k].parameter.value;
    const double certified = problem.parameters[k].certified;
    const double lre = log_relative_error(value, certified);
    out.parameters.push_back({problem.parameters[k].name, value, certified, lre});
    out.lre_params = std::min(out.lre_params, lre);
  }
  out.ssr = out.result.metrics.ssr;
  out.certified_ssr = problem.certified_ssr;
  out.lre_ssr = log_relative_error(out.ssr, out.certified_ssr);
  return out;
}

nlohmann::json to_json(const NistOutcome& o) {
  nlohmann::json parameters = nlohmann::json::array();
  for (const auto& p : o.parameters) {
    parameters.push_back({{"name", p.name}, {"value", p.value}, {"certified", p.certified}, {"lre", p.lre}});
  }
  return {{"name", o.name},
          {"start", o.start},
          {"parameters", parameters},
          {"ssr", o.ssr},
          {"certified_ssr", o.certified_ssr},
          {"lre_params", o.lre_params},
          {"lre_ssr", o.lre_ssr},
          {"status", to_string(o.status)},
          {"evaluations", o.evaluations},
          {"seconds", o.seconds}};
}

}  // namespace fitbench::core
