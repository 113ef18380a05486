#include "command_support.h"

#include <cstdio>
#include <filesystem>

#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/models/registry.h"
#include "option_checks.h"

namespace fitbench::cli {

const models::Model& find_model(const std::string& name, const std::string& where) {
  return models::Registry::instance().require(name, where);
}

std::pair<std::string, std::string> locate(const std::string& data, const std::string& card) {
  if (!card.empty()) return {card, data};
  if (std::filesystem::path(data).extension() == ".json") return {data, ""};
  return {io::default_card_path(data), data};
}

std::string fmt(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

core::FitOptions& solver_options() {
  static core::FitOptions options;
  return options;
}

void add_solver_options(CLI::App* sub) {
  core::FitOptions& options = solver_options();
  sub->add_option("--max-iterations", options.max_iterations, "Ceres iteration budget")
      ->capture_default_str()
      ->check(whole_number(1, 100000000));
  sub->add_option("--linear-solver", options.linear_solver,
                  "how each step is solved: qr (dense QR of the Jacobian), cholesky (normal equations: less "
                  "memory and time on long records) or auto (qr up to 100000 rows, cholesky above)")
      ->capture_default_str()
      ->check(CLI::IsMember({core::kLinearSolverAuto, core::kLinearSolverQr, core::kLinearSolverCholesky}));
}

}  // namespace fitbench::cli
