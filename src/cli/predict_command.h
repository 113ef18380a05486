#pragma once
// `fitbench predict FIT.json [--quantity model] (--at X1,X2,... | --range LO HI [--points N] [--log])
//  [--sigma] [-o OUT.csv] [--allow-unconverged]`: the fitted model itself, for a fit JSON of any
// model (or of refine's final model, e.g. "tail_sine+bias"), at values of its input (SI), with --sigma
// each value's standard error by the delta method through the fit's covariance (core/predict.h).
// CSV header "<input> [<unit>],<output> [<unit>],<output>_sigma [<unit>]", one output per channel of
// a multi-output model. The default quantity for every model except ipmc and ipmc_fin.
//
// `fitbench predict FIT.json [--quantity bode|speed|efficiency] (--frequency F1,F2,... | --range LO HI
//  --points N [--log]) [-o OUT.csv] [--allow-unconverged] [--wave sine|square] [--harmonics N]
//  [--amplitude V] [--beta B] [--drag DRAG.json | --C_D X --S S --rho R]`:
// the forward models of an IPMC tail fed by a fitted parameter JSON (models `ipmc`, `ipmc_fin`; bode
// is their default quantity);
// fitbench/sim/forward.h states the JSON fields read, the equations (000 eqs. 2–4, 49–52; 001
// eq. 2/16 and how ours differs), units and failure modes; README "Forward models: fitbench predict".
//
//   bode        f_Hz,mag_m_per_V,mag_dB_re_1m_per_V,phase_deg,slope_mag_rad_per_V,slope_phase_deg
//               tip displacement and slope per volt, phases unwrapped along the frequencies
//   speed       f_Hz,U_m_per_s: the self-propelled speed (000 eq. 51; --wave square: eq. 52 with
//               --harmonics odd harmonics, default 3)
//   efficiency  f_Hz,U_m_per_s,thrust_N,power_W,efficiency_1: Lighthill's thrust, hydrodynamic power
//               and Froude efficiency at that speed
// Frequencies [Hz]: --frequency, a comma-separated strictly increasing list, or --range LO HI with
// --points N (default 50), linear or with --log logarithmic. Drive: --amplitude [V] (default 3.3),
// --wave sine (default) or square. Virtual mass m = π S_c² ρ β/4 with --beta (default 1). Body drag
// (speed, efficiency only; no defaults): --drag DRAG.json (a fit of model `drag`: parameters.C_D,
// constants.S and rho) or all of --C_D, --S [m^2, or with a unit: "218 cm^2"] and --rho [kg/m^3, or
// with a unit]. The options of the drive and drag are errors with --quantity bode (they would be
// ignored). A fit whose status is not "converged" is refused unless --allow-unconverged; names in
// covariance.not_identifiable give a warning on stderr (the prediction uses the point values).
// Output: CSV to OUT.csv (atomically: io::write_output; "wrote OUT.csv" on stdout) or, without
// -o, to stdout. The same input gives the same bytes.
//
// Wiring in main.cc:  auto* predict = fitbench::cli::add_predict_command(app);
//                     ...  if (*predict) return fitbench::cli::run_predict_command();
// run_predict_command() throws fitbench::InputError naming the file and field (e.g.
// "fit.json: constants.L0", "fit.json: model") or the option; main maps it to exit code 2 and
// nothing is written. CLI11 usage errors (--drag with --C_D, --frequency with --range) exit 2 too.
#include <CLI/CLI.hpp>

namespace fitbench::cli {

// Registers the subcommand on `app`; the options live until the program ends.
CLI::App* add_predict_command(CLI::App& app);

// Runs it after app.parse(); writes the CSV; returns kExitSuccess.
int run_predict_command();

}  // namespace fitbench::cli
