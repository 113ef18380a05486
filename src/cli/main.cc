// fitbench command line: one file per command (src/cli/<command>_command.h says what it does); this
// file registers them, parses, and maps the three kinds of error to exit codes: 0 success, 1 a fit ran
// but failed or did not converge, 2 bad input, configuration or usage (nothing written), 3 internal
// error.
#include <algorithm>
#include <csignal>
#include <iostream>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include "fitbench/errors.h"
#include "fitbench/io/files.h"
#include "fitbench/models/row_threads.h"
#include "fitbench/version.h"
#include "fit_command.h"
#include "global_bench_command.h"
#include "hydro_command.h"
#include "models_command.h"
#include "nist_command.h"
#include "option_checks.h"
#include "predict_command.h"
#include "profile_command.h"
#include "refine_command.h"
#include "run_command.h"
#include "simulate_command.h"
#include "synth_command.h"
#include "tables_command.h"

int main(int argc, char** argv) {
  // Ceres logs through glog; what it reports (e.g. a covariance it cannot invert) reaches the user
  // as the fit status, warnings and covariance message instead.
  // Plots are drawn by gnuplot through a pipe: if it dies early, a write must fail (and be reported
  // through its exit status) rather than kill fitbench with SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  // An interrupted run leaves no temporary file behind (io/files.h).
  fitbench::io::remove_temporaries_on_signals();
  google::InitGoogleLogging(argv[0]);
  FLAGS_minloglevel = google::GLOG_FATAL;
  FLAGS_logtostderr = true;
  CLI::App app{"fitbench: identify the parameters of physical models of biomimetic swimming robots"};
  app.set_version_flag("--version", std::string(fitbench::kVersion));
  app.require_subcommand(1);

  namespace cli = fitbench::cli;
  auto* fit = cli::add_fit_command(app);
  auto* run = cli::add_run_command(app);
  auto* merge = cli::add_merge_command(app);
  auto* nist = cli::add_nist_command(app);
  auto* bench = cli::add_bench_command(app);
  auto* refine = cli::add_refine_command(app);
  auto* models = cli::add_models_command(app);
  auto* synth = cli::add_synth_command(app);
  auto* simulate = cli::add_simulate_command(app);
  auto* tables = cli::add_tables_command(app);
  auto* bench_global = cli::add_global_bench_command(app);
  auto* hydro = cli::add_hydro_command(app);
  auto* predict = cli::add_predict_command(app);
  auto* profile = cli::add_profile_command(app);

  // Every command evaluates its rows on all cores unless told otherwise; the values do not depend
  // on the thread count (models/row_threads.h).
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    sub->add_option("--threads", threads,
                    "threads that evaluate the rows of a fit (default: all cores); the results do not depend on it")
        ->capture_default_str()
        ->check(fitbench::cli::whole_number(1, 1024));
  }

  // A misspelt command deserves better than CLI11's "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    const std::string command = argv[1];
    bool known = false;
    std::string list;
    for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      known = known || sub->get_name() == command;
      list += (list.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "fitbench: error: unknown command '" << command << "' (commands: " << list
                << "; see fitbench --help)\n";
      return fitbench::kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);  // --help, --version
    std::cerr << fitbench::cli::parse_error_line(e, argc > 1 && argv[1][0] != '-' ? argv[1] : "") << "\n";
    return fitbench::kExitBadInput;
  }

  fitbench::models::set_row_threads(threads);
  try {
    fitbench::cli::refuse_empty_paths(app);
    if (*fit) return cli::run_fit_command();
    if (*run) return cli::run_run_command();
    if (*merge) return cli::run_merge_command();
    if (*refine) return cli::run_refine_command();
    if (*models) return cli::run_models_command();
    if (*simulate) return cli::run_simulate_command();
    if (*tables) return cli::run_tables_command();
    if (*bench_global) return cli::run_global_bench_command();
    if (*hydro) return cli::run_hydro_command();
    if (*predict) return cli::run_predict_command();
    if (*profile) return cli::run_profile_command();
    if (*nist) return cli::run_nist_command();
    if (*bench) return cli::run_bench_command();
    if (*synth) return cli::run_synth_command(argc, argv);
  } catch (const fitbench::InputError& e) {
    std::cerr << "fitbench: error: " << fitbench::printable(e.what()) << "\n";
    return fitbench::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "fitbench: internal error: " << fitbench::printable(e.what()) << " (please report this)\n";
    return fitbench::kExitInternal;
  }
  return fitbench::kExitBadInput;
}
