#include "tables_command.h"

#include <iostream>
#include <string>

#include "fitbench/errors.h"
#include "fitbench/io/files.h"
#include "fitbench/tables/tables.h"

namespace fitbench::cli {
namespace {

struct TablesOptions {
  std::string selector, output;
};

TablesOptions& options() {
  static TablesOptions o;
  return o;
}

}  // namespace

CLI::App* add_tables_command(CLI::App& app) {
  TablesOptions& o = options();
  auto* sub = app.add_subcommand(
      "tables", "regenerate the source papers' published numbers from their printed inputs; match/deviates/inconsistent");
  sub->add_option("ID", o.selector, "an entry id, or a prefix such as 004 or 004.table3 (default: all)");
  sub->add_option("-o,--output", o.output, "write the JSON here (atomically)");
  return sub;
}

int run_tables_command() {
  const TablesOptions& o = options();
  const auto entries = tables::select_entries(tables::regenerate_tables(), o.selector);
  io::check_outputs({}, {{"-o", o.output}});
  if (!o.output.empty()) io::write_output(o.output, tables::to_json(entries, o.selector).dump(2) + "\n");
  // With -o - the JSON alone is on standard output; the table goes to standard error.
  const bool to_stdout = io::is_standard_output(o.output);
  (to_stdout ? std::cerr : std::cout) << tables::to_text(entries);
  if (!o.output.empty() && !to_stdout) std::cout << "\nwrote " << o.output << "\n";
  return kExitSuccess;
}

}  // namespace fitbench::cli
