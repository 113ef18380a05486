#include "profile_command.h"

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/profile.h"
#include "fitbench/core/take_from.h"
#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/io/files.h"
#include "fitbench/report/plot.h"
#include "fitbench/version.h"
#include "command_support.h"
#include "option_checks.h"

namespace fs = std::filesystem;

namespace fitbench::cli {
namespace {

struct ProfileCommandOptions {
  std::string fit, parameter, out;
  std::size_t points = core::kDefaultProfilePoints;
  std::vector<double> range;
  bool quiet = false;
};

ProfileCommandOptions& options() {
  static ProfileCommandOptions o;
  return o;
}

// A string member of the fit's provenance, which must be there.
std::string provenance_path(const core::FitResult& fit, const std::string& fit_path, const std::string& member) {
  const auto it = fit.provenance.find(member);
  if (it == fit.provenance.end() || !it->is_string() || it->get<std::string>().empty()) {
    throw InputError(fit_path + ": provenance." + member, "missing: a profile re-loads the fit's data and card from its "
                                                          "provenance (as fitbench fit -o and fitbench run write it)");
  }
  return it->get<std::string>();
}

// `actual` must be the SHA-256 the fit recorded for `path`.
void check_unchanged(const std::string& path, const std::string& actual, const core::FitResult& fit,
                     const std::string& fit_path, const std::string& member) {
  const std::string recorded = fit.provenance.value(member, std::string());
  if (actual != recorded) {
    throw InputError(path, "changed since the fit: its SHA-256 is " + actual + ", " + fit_path + " records " +
                               (recorded.empty() ? std::string("none") : recorded) + " (provenance." + member +
                               "); fit it again before profiling");
  }
}

int cmd_profile(const ProfileCommandOptions& o) {
  const io::InputFile file = io::read_input_file(o.fit, "fit JSON", io::kMaxJsonFileBytes);
  const core::FitResult fit = core::FitResult::from_json(io::parse_json(file.bytes, o.fit, true), o.fit);
  if (!fit.converged()) {
    throw InputError(o.fit + ": status", std::string("is '") + core::to_string(fit.status) +
                                             "': a profile starts from a converged fit");
  }
  if (fit.provenance.contains("joint")) {
    throw InputError(o.fit + ": provenance.joint", "a joint fit cannot be profiled yet: profile one experiment's fit");
  }
  const std::string card_path = provenance_path(fit, o.fit, "card");
  const std::string data_path = provenance_path(fit, o.fit, "dataset");
  const io::Card card = io::read_card(card_path, data_path);
  check_unchanged(card_path, card.sha256, fit, o.fit, "card_sha256");
  if (card.model != fit.model) {
    throw InputError(o.fit + ": model", "is '" + printable(fit.model) + "' but its card " + card_path + " fits '" +
                                            card.model + "': only a fit of the card's own model can be profiled "
                                            "(not refine's final fit with effects)");
  }
  const models::Model& model = find_model(card.model, "card " + card.path + ": model");
  core::Dataset dataset = core::load_dataset(card, model);
  check_unchanged(data_path, dataset.data_sha256, fit, o.fit, "dataset_sha256");
  core::ParameterTable table = core::make_parameter_table(model, dataset);
  if (const auto from = fit.provenance.find("from"); from != fit.provenance.end()) {
    const std::string from_path = from->is_object() ? from->value("file", std::string()) : std::string();
    const io::InputFile source = io::read_input_file(from_path, "fit JSON (provenance.from)", io::kMaxJsonFileBytes);
    if (source.sha256 != from->value("sha256", std::string())) {
      throw InputError(from_path, "changed since the fit took parameters from it (provenance.from.sha256): fit it again");
    }
    (void)core::take_from_fit(model, table, io::parse_json(source.bytes, from_path), from_path, source.sha256);
  }
  core::ProfileOptions po;
  po.points = o.points;
  if (o.range.size() == 2) {
    po.low = o.range[0];
    po.high = o.range[1];
  }
  const core::ProfileResult result = core::profile_likelihood(model, dataset, table, fit, o.parameter, po, fit.options);

  const fs::path dir = o.out.empty() ? fs::path(o.fit).parent_path() : fs::path(o.out);
  const std::string stem = fs::path(o.fit).stem().string() + ".profile_" + o.parameter;
  const std::string json_path = (dir / (stem + ".json")).string();
  const std::string svg_path = (dir / (stem + ".svg")).string();
  const bool plot = report::gnuplot_available();
  io::check_outputs({{"the fit", o.fit}, {"the card", card.path}, {"the data file", card.data_path}},
                    {{"the profile", json_path}, {"the plot", plot ? svg_path : ""}});
  nlohmann::json document = result.to_json();
  document["fitbench_version"] = kVersion;
  document["provenance"] = {{"fit", o.fit},
                            {"fit_sha256", file.sha256},
                            {"card", card.path},
                            {"card_sha256", card.sha256},
                            {"dataset", card.data_path},
                            {"dataset_sha256", dataset.data_sha256},
                            {"solver", fit.options.to_json()},
                            {"fitbench_version", kVersion}};
  if (!dir.empty()) fs::create_directories(dir);
  io::OutputSet written;
  written.add(json_path, document.dump(2) + "\n");
  if (plot) {
    try {
      report::plot_profile_svg(result, written.rendered(svg_path));
    } catch (const InputError& e) {
      written.rethrow_for_final(e);
    }
  }
  written.commit_all();
  if (!o.quiet) {
    std::cout << result.report() << "\nwrote " << json_path << "\n";
    if (plot) std::cout << "wrote " << svg_path << "\n";
  }
  if (!plot) std::cerr << "fitbench profile: no plot: gnuplot not found (Debian: apt-get install gnuplot-nox)\n";
  return kExitSuccess;
}

}  // namespace

CLI::App* add_profile_command(CLI::App& app) {
  ProfileCommandOptions& o = options();
  auto* sub = app.add_subcommand("profile", "profile likelihood of one parameter of a fit: hold it on a grid, refit the "
                                            "others, report where the cost rises past the 95% level");
  sub->add_option("FIT", o.fit, "fit JSON (fitbench fit -o, fitbench run)")->required();
  sub->add_option("PARAM", o.parameter, "the parameter to profile")->required();
  sub->add_option("--points", o.points, "grid points (plus the estimate)")->capture_default_str()->check(whole_number(3, 10000));
  sub->add_option("--range", o.range, "the grid's range LO HI (SI; default: +-4 standard errors, or the bounds)")
      ->expected(2)
      ->check(finite_number());
  sub->add_option("--out", o.out, "folder of the outputs (default: the fit's folder)");
  sub->add_flag("-q,--quiet", o.quiet, "no report on stdout");
  return sub;
}

int run_profile_command() { return cmd_profile(options()); }

}  // namespace fitbench::cli
