#pragma once
// `fitbench tables [ID] [-o OUT.json]`: regenerates the published numbers of the source papers from
// their printed inputs and prints them against the published ones, with the relative deviation and
// a status (fitbench/tables/tables.h states the rule). ID selects one entry or a group by prefix
// ("004", "004.table3"); with -o the JSON goes to OUT.json, atomically. The same build always writes
// the same bytes: `build/fitbench tables -o fits/tables/tables.json` reproduces the shipped file.
//
// Wiring in main.cc:  auto* tables = fitbench::cli::add_tables_command(app);
//                     ...  if (*tables) return fitbench::cli::run_tables_command();
// run_tables_command() throws fitbench::InputError for an ID that selects nothing (the message lists
// the known ids); nothing is written then.
#include <CLI/CLI.hpp>

namespace fitbench::cli {

// Registers the subcommand on `app`; the options live until the program ends.
CLI::App* add_tables_command(CLI::App& app);

// Runs it after app.parse(); prints the text report on stdout; returns the exit code (kExitSuccess).
int run_tables_command();

}  // namespace fitbench::cli
