#pragma once
// What the pieces of the tables' regeneration share (tables.h is the public contract): an entry as
// each paper's file describes it (Regeneration: the printed numbers, the formula and its inputs), the
// engine's functions that evaluate one over the inputs' rounding (tables_engine.cc), and the number
// formats of the notes. One file per paper gives its entries: paper_000.cc, paper_001.cc,
// paper_002.cc, paper_004.cc.
#include <functional>
#include <string>
#include <vector>

#include "fitbench/constants.h"
#include "fitbench/tables/tables.h"

namespace fitbench::tables::detail {

constexpr double kDegreesPerRadian = 180.0 / kPi;
constexpr double kFullTurnRad = 2.0 * kPi;

using Formula = std::function<double(const std::vector<double>&)>;

// What an entry regenerates and what it is compared with.
struct Regeneration {
  std::string id, quantity, unit, published_as_printed;
  std::vector<TableInput> published_parts;  // the printed number(s) the published value is made of
  Formula published_formula;
  std::vector<TableInput> inputs;
  Formula formula;
  double period = 0.0;  // > 0 for an angle (2π in rad, 360 in deg)
};

// %g with `significant` digits, exponents as "e8" / "e-4"; `keep_zeros` keeps trailing zeros (29.0).
std::string fmt(double v, int significant = 4, bool keep_zeros = false);

// A computed value: four significant digits, trailing zeros kept.
std::string fmt_fixed_digits(double v);

// A value quoted in a note: three significant digits, trailing zeros kept.
std::string fmt3(double v);

// "+1.23%" for a relative difference of 0.0123.
std::string percent(double relative);

// The entry of a regeneration: both values at the nominal inputs, their intervals and the status.
TableEntry make_entry(const Regeneration& r);

// For a match that the rounding of one coarsely printed input carries: what the rule would give
// with that input exact. "" when the match does not depend on it.
std::string match_dependence(const Regeneration& r, const TableEntry& e);

TableInput printed(const std::string& name, double value, double half_unit, const std::string& unit,
                   const std::string& as_printed, const std::string& source);

double identity(const std::vector<double>& x);  // x[0]
double ratio(const std::vector<double>& x);     // x[0] / x[1]

// The papers' entries, one file each.
std::vector<TableEntry> paper_000();
std::vector<TableEntry> paper_001();
std::vector<TableEntry> paper_002();
std::vector<TableEntry> paper_004();

}  // namespace fitbench::tables::detail
