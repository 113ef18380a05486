#include "synth_command.h"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "fitbench/core/synth.h"
#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/io/files.h"
#include "fitbench/io/units.h"
#include "command_support.h"
#include "option_checks.h"

namespace fs = std::filesystem;

namespace fitbench::cli {
namespace {

// "name=value" or "name=value unit" pairs.
std::pair<std::string, double> parse_assignment(const std::string& text, const std::string& option,
                                                const std::string& si_unit_hint = "") {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(option + " " + text, "expected NAME=VALUE");
  const std::string name = text.substr(0, eq), rest = text.substr(eq + 1);
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(rest, &used);
  } catch (...) {
    throw InputError(option + " " + text, "the value '" + rest + "' is not a number");
  }
  if (!std::isfinite(v)) throw InputError(option + " " + text, "the value '" + rest + "' is not a finite number");
  std::string unit = rest.substr(used);
  unit.erase(0, unit.find_first_not_of(' '));
  if (!unit.empty() && !si_unit_hint.empty()) {
    v = fitbench::io::Units::instance().to_si(unit, si_unit_hint, option + " " + text)(v);
  } else if (!unit.empty()) {
    throw InputError(option + " " + text, "give the value in SI (no unit)");
  }
  return {name, v};
}

struct SynthCommandOptions {
  std::string model, out, title, source;
  std::vector<std::string> params, consts, units;
  std::vector<double> range;
  core::SynthOptions synth;
};

SynthCommandOptions& options() {
  static SynthCommandOptions o;
  return o;
}

}  // namespace

CLI::App* add_synth_command(CLI::App& app) {
  SynthCommandOptions& o = options();
  auto* synth = app.add_subcommand("synth", "write a synthetic dataset (CSV + card) from any registered model");
  synth->add_option("MODEL", o.model, "model name (see fitbench models)")->required();
  synth->add_option("-o,--output", o.out, "CSV file to write; the card goes next to it as .json")->required();
  synth->add_option("--param", o.params, "NAME=VALUE (SI), default: the model's example")->take_all();
  synth->add_option("--const", o.consts, "NAME=VALUE [UNIT], default: the model's example");
  synth->add_option("--range", o.range, "MIN MAX of the input variable (SI), MIN < MAX")
      ->expected(2)
      ->check(finite_number());
  synth->add_option("--points", o.synth.points, "number of rows")
      ->check(whole_number(2, core::kMaxSynthPoints));
  synth->add_option("--noise", o.synth.noise_sigma, "output noise std. dev. (SI)")->check(finite_number());
  synth->add_option("--seed", o.synth.seed, "random seed")
      ->capture_default_str()
      ->check(whole_number(0, UINT64_MAX));
  synth->add_option("--unit", o.units, "VAR=UNIT: write a column in this unit (e.g. F=mN)");
  synth->add_option("--output-unit", o.synth.output_unit, "SI unit of a free-dimension output (e.g. m, V)");
  synth->add_option("--title", o.title, "card title");
  synth->add_option("--source", o.source, "what the data imitates (recorded in the card)");
  return synth;
}

int run_synth_command(int argc, char** argv) {
  SynthCommandOptions& o = options();
  const auto& model = find_model(o.model, "synth MODEL");
  for (const auto& s : o.params) {
    if (!o.synth.parameters.insert(parse_assignment(s, "--param")).second) {
      throw InputError("--param " + s, "the parameter is given twice: give each --param once");
    }
  }
  for (const auto& s : o.consts) {
    const auto name = s.substr(0, s.find('='));
    std::string si;
    for (const auto& c : model.spec.constants) if (c.name == name) si = c.si_unit;
    if (!o.synth.constants.insert(parse_assignment(s, "--const", si)).second) {
      throw InputError("--const " + s, "the constant is given twice: give each --const once");
    }
  }
  for (const auto& s : o.units) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw InputError("--unit " + s, "expected VAR=UNIT");
    o.synth.units[s.substr(0, eq)] = s.substr(eq + 1);
  }
  if (o.range.size() == 2) {
    o.synth.input_range = {{o.range[0], o.range[1]}};
  }
  o.synth.title = o.title;
  o.synth.source = o.source;
  std::string command = "fitbench";
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a.find(' ') != std::string::npos) a = "'" + a + "'";
    command += " " + a;
  }
  o.synth.command_line = command;
  if (io::is_standard_output(o.out)) {
    throw InputError("synth -o " + o.out, "must name a file: the card is written next to it");
  }
  io::check_outputs({}, {{"-o", o.out}, {"the card", io::default_card_path(o.out)}});
  const auto out = core::synthesize(model, o.synth, fs::path(o.out).filename().string());
  io::OutputSet written;
  written.add(o.out, out.csv);
  written.add(io::default_card_path(o.out), out.card.dump(2) + "\n");
  written.commit_all();
  std::cout << "wrote " << o.out << " and " << io::default_card_path(o.out) << "\n";
  return kExitSuccess;
}

}  // namespace fitbench::cli
