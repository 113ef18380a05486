#include "predict_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "fitbench/core/fit.h"
#include "fitbench/core/predict.h"
#include "fitbench/errors.h"
#include "fitbench/io/files.h"
#include "fitbench/io/units.h"
#include "fitbench/sim/forward.h"
#include "option_checks.h"
#include "option_quantity.h"

namespace fitbench::cli {
namespace {

namespace fw = sim::forward;

struct PredictCliOptions {
  std::string fit, output, quantity, wave = "sine", drag, S, rho;
  std::vector<double> frequencies, range, at;
  int points = 50, harmonics = 3;
  bool log = false, allow_unconverged = false, with_sigma = false;
  double amplitude = 3.3, beta = 1.0, C_D = 0.0;
  // The options, to tell whether one was given.
  CLI::Option *at_opt = nullptr, *frequency_opt = nullptr, *range_opt = nullptr, *points_opt = nullptr, *log_opt = nullptr,
              *wave_opt = nullptr, *harmonics_opt = nullptr, *amplitude_opt = nullptr, *beta_opt = nullptr,
              *drag_opt = nullptr, *cd_opt = nullptr, *s_opt = nullptr, *rho_opt = nullptr;
};

PredictCliOptions& options() {
  static PredictCliOptions o;
  return o;
}

bool given(const CLI::Option* o) { return o != nullptr && o->count() > 0; }

void positive(double v, const std::string& option, const std::string& unit) {
  if (!std::isfinite(v) || !(v > 0.0)) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%g", v);
    throw InputError("predict " + option, std::string("must be finite and > 0") + (unit.empty() ? "" : " [" + unit + "]") +
                                              ", got " + buf);
  }
}

std::string cell(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", v == 0.0 ? 0.0 : v);
  return buf;
}

// --quantity model: the fitted model itself at --at or a --range grid of its input, with --sigma the
// delta-method standard error of each value (core/predict.h), as CSV: "<input> [<unit>]", then per
// output (or channel) "<name> [<unit>]" and "<name>_sigma [<unit>]".
std::string model_csv(const PredictCliOptions& o) {
  core::FitResult fit = core::read_fit_json(o.fit);
  if (!fit.converged() && !o.allow_unconverged) {
    throw InputError(o.fit + ": status", std::string("the fit is '") + core::to_string(fit.status) +
                                             "', not 'converged': its values are not a minimum of the fit; refit, or "
                                             "pass --allow-unconverged to use them anyway");
  }
  std::vector<double> x;
  if (given(o.at_opt)) {
    x = o.at;
  } else if (given(o.range_opt)) {
    const double lo = o.range[0], hi = o.range[1];
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo) || (o.log && !(lo > 0.0))) {
      throw InputError("predict --range", std::string("need LO < HI, finite") + (o.log ? ", LO > 0 with --log" : "") +
                                              "; got " + cell(lo) + " " + cell(hi));
    }
    for (int i = 0; i < o.points; ++i) {
      const double t = static_cast<double>(i) / (o.points - 1);
      x.push_back(i == o.points - 1 ? hi : o.log ? lo * std::pow(hi / lo, t) : lo + (hi - lo) * t);
    }
  } else {
    throw InputError("predict --at", "missing: give --at X1,X2,... or --range LO HI [--points N] [--log] (the model's input, SI)");
  }
  const core::Prediction p = core::predict(fit, x);
  if (o.with_sigma && !p.band) std::cerr << "fitbench predict: warning: " << o.fit << ": no band: " << p.band_message << "\n";
  std::string csv = p.input + " [" + p.input_unit + "]";
  for (const auto& c : p.channels) {
    csv += "," + c.name + " [" + c.unit + "]";
    if (o.with_sigma) csv += "," + c.name + "_sigma [" + c.unit + "]";
  }
  csv += "\n";
  for (std::size_t j = 0; j < x.size(); ++j) {
    csv += cell(x[j]);
    for (const auto& c : p.channels) {
      csv += "," + cell(c.value[j]);
      if (o.with_sigma) csv += "," + cell(c.stderr_value[j]);
    }
    csv += "\n";
  }
  return csv;
}

}  // namespace

CLI::App* add_predict_command(CLI::App& app) {
  PredictCliOptions& o = options();
  auto* sub = app.add_subcommand(
      "predict", "predictions from a fit JSON with their band (any model); an IPMC tail's Bode data, swimming speed, efficiency (CSV)");
  sub->add_option("FIT", o.fit, "fit JSON (fitbench fit -o)")->required();
  sub->add_option("--quantity", o.quantity,
                  "model (the fitted model at --at or --range; the default except for ipmc and ipmc_fin), bode (their "
                  "default), speed or efficiency")
      ->check(CLI::IsMember({"model", "bode", "speed", "efficiency"}));
  o.at_opt = sub->add_option("--at", o.at, "--quantity model: values X1,X2,... of the model's input (SI)")
                 ->delimiter(',')
                 ->allow_extra_args(false)
                 ->check(finite_number());
  o.frequency_opt = sub->add_option("--frequency", o.frequencies, "frequencies F1,F2,... [Hz], strictly increasing")
                        ->delimiter(',')
                        ->allow_extra_args(false);
  o.range_opt = sub->add_option("--range", o.range, "LO HI: a grid of --points values of the input (frequencies [Hz] for "
                                                    "bode, speed, efficiency)")->expected(2);
  o.points_opt = sub->add_option("--points", o.points, "number of frequencies of --range (default 50)")
                     ->capture_default_str()
                     ->check(whole_number(2, 1000000));
  o.log_opt = sub->add_flag("--log", o.log, "logarithmic --range grid");
  o.frequency_opt->excludes(o.range_opt);
  o.at_opt->excludes(o.range_opt)->excludes(o.frequency_opt);
  o.points_opt->needs(o.range_opt);
  o.log_opt->needs(o.range_opt);
  sub->add_option("-o,--output", o.output, "CSV file to write (default: stdout)");
  sub->add_flag("--allow-unconverged", o.allow_unconverged, "use a fit whose status is not \"converged\"");
  sub->add_flag("--sigma", o.with_sigma,
                "add each quantity's standard deviation (<column>_sigma), carried from the fit's covariance");
  o.wave_opt = sub->add_option("--wave", o.wave, "drive: sine (default) or square")
                   ->check(CLI::IsMember({"sine", "square"}))
                   ->capture_default_str();
  o.harmonics_opt = sub->add_option("--harmonics", o.harmonics, "odd harmonics of the square wave kept (default 3: n = 1, 3, 5)")
                        ->capture_default_str();
  o.amplitude_opt = sub->add_option("--amplitude", o.amplitude, "drive amplitude A [V] (default 3.3)")->capture_default_str();
  o.beta_opt = sub->add_option("--beta", o.beta, "beta of the virtual mass m = pi S_c^2 rho beta / 4 (default 1)")
                   ->capture_default_str();
  o.drag_opt = sub->add_option("--drag", o.drag, "body drag: a fit JSON of model drag (parameters.C_D, constants.S, rho)");
  o.cd_opt = sub->add_option("--C_D", o.C_D, "body drag coefficient C_D [1] (instead of --drag)");
  o.s_opt = sub->add_option("--S", o.S, "wetted surface area S [m^2], or with a unit, e.g. \"218 cm^2\"");
  o.rho_opt = sub->add_option("--rho", o.rho, "fluid density [kg/m^3], or with a unit");
  o.drag_opt->excludes(o.cd_opt)->excludes(o.s_opt)->excludes(o.rho_opt);
  return sub;
}

int run_predict_command() {
  PredictCliOptions& o = options();
  io::check_outputs({{"the fit JSON", o.fit}, {"--drag", o.drag}}, {{"-o", o.output}});
  if (o.quantity.empty()) {
    // The IPMC forward models' own default (sim/forward.h: the models they take) is the Bode data.
    const std::string model = core::read_fit_json(o.fit).model;
    const std::vector<std::string> tails = fw::supported_models();
    o.quantity = std::find(tails.begin(), tails.end(), model) != tails.end() ? "bode" : "model";
  }
  if (o.quantity == "model") {
    const std::vector<const CLI::Option*> refused = {o.frequency_opt, o.wave_opt, o.harmonics_opt, o.amplitude_opt,
                                                     o.beta_opt,      o.drag_opt, o.cd_opt,        o.s_opt, o.rho_opt};
    for (const CLI::Option* opt : refused) {
      if (given(opt)) {
        throw InputError("predict " + opt->get_name(), "not used by --quantity model (give the input with --at or --range)");
      }
    }
    const std::string csv = model_csv(o);
    if (o.output.empty()) {
      std::cout << csv;
    } else {
      io::write_output(o.output, csv);
      if (!io::is_standard_output(o.output)) std::cout << "wrote " << o.output << " (the fitted model and its band)\n";
    }
    return kExitSuccess;
  }
  if (given(o.at_opt)) throw InputError("predict --at", "applies to --quantity model; give --frequency for " + o.quantity);
  fw::PredictOptions p;
  p.with_sigma = o.with_sigma;
  p.quantity = o.quantity == "speed" ? fw::Quantity::kSpeed
               : o.quantity == "efficiency" ? fw::Quantity::kEfficiency
                                            : fw::Quantity::kBode;

  const fw::TailModel tail = fw::TailModel::read(o.fit, o.allow_unconverged);

  // Frequencies.
  std::vector<double> f;
  if (given(o.frequency_opt)) {
    f = o.frequencies;
    fw::check_frequencies(f, "predict --frequency");
  } else if (given(o.range_opt)) {
    f = fw::frequency_range(o.range[0], o.range[1], o.points, o.log);
  } else {
    throw InputError("predict --frequency", "missing: give --frequency F1,F2,... [Hz] or --range LO HI [--points N] [--log]");
  }

  // Drive and drag: only for speed and efficiency.
  const std::vector<const CLI::Option*> swimming_options = {o.wave_opt, o.harmonics_opt, o.amplitude_opt, o.beta_opt,
                                                            o.drag_opt, o.cd_opt,        o.s_opt,         o.rho_opt};
  if (p.quantity == fw::Quantity::kBode) {
    for (const CLI::Option* opt : swimming_options) {
      if (given(opt)) {
        throw InputError("predict " + opt->get_name(),
                         "not used by --quantity bode (the Bode data are per volt); it applies to speed and efficiency");
      }
    }
  } else {
    p.drive.wave = o.wave == "square" ? fw::Wave::kSquare : fw::Wave::kSine;
    if (given(o.harmonics_opt) && p.drive.wave == fw::Wave::kSine) {
      throw InputError("predict --harmonics", "applies to --wave square only");
    }
    if (o.harmonics < 1) throw InputError("predict --harmonics", "must be >= 1, got " + std::to_string(o.harmonics));
    p.drive.harmonics = o.harmonics;
    positive(o.amplitude, "--amplitude", "V");
    p.drive.amplitude_V = o.amplitude;
    positive(o.beta, "--beta", "");
    p.beta = o.beta;
    if (given(o.drag_opt)) {
      p.drag = fw::BodyDrag::read(o.drag, o.allow_unconverged);
    } else if (given(o.cd_opt) || given(o.s_opt) || given(o.rho_opt)) {
      for (const CLI::Option* opt : {o.cd_opt, o.s_opt, o.rho_opt}) {
        if (!given(opt)) {
          throw InputError("predict " + opt->get_name(),
                           "missing: the body drag needs all of --C_D, --S [m^2] and --rho [kg/m^3] (or --drag DRAG.json)");
        }
      }
      positive(o.C_D, "--C_D", "");
      fw::BodyDrag d;
      d.C_D = o.C_D;
      d.S_m2 = positive_quantity(o.S, "predict --S", "m^2");
      d.rho_kg_m3 = positive_quantity(o.rho, "predict --rho", "kg/m^3");
      p.drag = d;
    } else {
      throw InputError("predict --drag", "missing: the " + o.quantity +
                                             " needs the body drag: --drag DRAG.json (a fit of model drag) or --C_D, --S "
                                             "[m^2] and --rho [kg/m^3] (000 Table I: 0.12, 218 cm^2, 1000)");
    }
  }

  const std::string csv = fw::predict_csv(tail, f, p);
  if (!tail.not_identifiable().empty()) {
    std::string names;
    for (const auto& n : tail.not_identifiable()) names += (names.empty() ? "" : ", ") + printable(n);
    std::cerr << "fitbench predict: warning: " << o.fit << ": covariance.not_identifiable lists " << names
              << "; the prediction uses the point values, which the data do not fix individually\n";
  }
  if (o.output.empty()) {
    std::cout << csv;
  } else {
    io::write_output(o.output, csv);
    if (!io::is_standard_output(o.output)) std::cout << "wrote " << o.output << " (" << f.size() << " frequencies, " << o.quantity << ", model " << tail.model()
              << ")\n";
  }
  return kExitSuccess;
}

}  // namespace fitbench::cli
