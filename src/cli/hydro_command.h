#pragma once
// `fitbench hydro --width W (--omega w | --frequency-hz f) [--rho R] [--eta E] [--json]`: Sader's
// hydrodynamic function of a rectangular beam of width W oscillating at ω in a viscous fluid
// (fitbench/models/hydrodynamics.h states the equations, ranges and accuracy). Prints Re, Γ_circ, Ω,
// Γ = Ω Γ_circ (real and imaginary parts), m_d = ρ π W²/4 [kg/m], the added mass per length
// m_d Re Γ [kg/m] and the damping coefficient per length m_d ω Im Γ [kg/(m s)]; --json prints the
// same as JSON (full precision, every quantity with its unit).
//
// Units: --width, --rho and --eta take a number in SI (m, kg/m^3, Pa s) or a number and a unit
// ("15 mm", "998.2 kg/m^3", "1.002 mPa.s"; converted by fitbench::io::Units). --omega [rad/s] and
// --frequency-hz [Hz] take plain numbers only: udunits treats rad as dimensionless, so a unit there
// could silently equate Hz with rad/s. Defaults: water as 000 states it, ρ = 1000 kg/m³ and
// η = 1.0e-3 Pa s (hydrodynamics::kWaterDensity, kWaterViscosity).
//
// Wiring in main.cc:  auto* hydro = fitbench::cli::add_hydro_command(app);
//                     ...  if (*hydro) return fitbench::cli::run_hydro_command();
// run_hydro_command() throws fitbench::InputError naming the option ("hydro --width", ...) for a
// value that does not parse, has a unit of the wrong dimension, is not finite and > 0, for neither of
// --omega/--frequency-hz given, and for an Re outside Sader's range [1e-6, 1e4]; main maps it to
// exit code 2. Giving both --omega and --frequency-hz is a usage error (exit code 2).
#include <CLI/CLI.hpp>

namespace fitbench::cli {

// Registers the subcommand on `app`; the options live until the program ends.
CLI::App* add_hydro_command(CLI::App& app);

// Runs it after app.parse(); prints the report (or JSON) on stdout; returns kExitSuccess.
int run_hydro_command();

}  // namespace fitbench::cli
