#pragma once
// `fitbench tables`: regenerates, from the inputs each source paper prints, the numbers that follow
// from them through the paper's own equations, and sets each against the number the paper publishes
// (papers in ../shared/seeds/, checked values in ../shared/notes/models.md §1–§3, §5). The 000 Γ1
// entries evaluate Sader's hydrodynamic function (fitbench/models/hydrodynamics.h) at the paper's
// identified ω1, Table II's W and §II's water ν (Re = W² ω1/(4ν); ρ_w cancels).
//
// Status rule (the same for every entry; nothing is tuned per entry):
//   * Every printed number carries its printed precision: half a unit of its last printed digit
//     ("0.519" ±0.0005, "23 mm" ±0.5 mm, "2.91e8 Pa" ±0.005e8 Pa). Numbers that are exact by
//     definition (the reference phase Δ1 = δ1 = 0 of 004 eq. 11), design dimensions (002's wire
//     anchor distances d1 = 70 mm, d2 = 100 mm; 004's 100 mm links) and conventional constants (000's
//     water ν = 10^-6 m²/s) carry none.
//   * The regenerated value is an interval: the formula evaluated at every corner of the box of its
//     inputs' rounding intervals (and at the nominal point); the interval spans the values found.
//     This bounds the propagated rounding when the formula is monotone in each input over its
//     rounding interval, which holds for every entry here (the intervals are small against the
//     curvature of the formulas; angles are unwrapped around the nominal value).
//   * The published value is an interval too: its own rounding (for 004 Table 3's λ = h/L, the
//     corners of h and L).
//   * match:        the two intervals overlap: the paper's printed inputs, equations and result are
//                   consistent within the paper's own rounding.
//   * deviates:     they do not overlap, but |regenerated − published| / |published| ≤
//                   kDeviatesThreshold (10 %): a small real discrepancy (a typo in the last digit, a
//                   value read off a plot, a slightly different input).
//   * inconsistent: beyond the threshold: the paper's own equations and inputs give a clearly
//                   different number. When the published value is 0 the relative deviation is
//                   undefined and any disagreement beyond rounding is `inconsistent`.
//   * unreproducible: the paper does not print what its number follows from (measured data shown only
//                   in a figure, formulas or settings left out): nothing is regenerated (regenerated
//                   and its interval are null in the JSON, "-" in the report) and the note says what
//                   is missing. Not a verdict on the paper's number.
// The deviation reported is the nominal one, (regenerated − published) / |published|.
//
// Units: every input is stored in SI (angles in rad); each entry states the unit its published and
// regenerated values are given in (SI, except angles a paper prints in degrees, given in "deg").
//
// Entry ids are "<paper>.<where>.<quantity>", e.g. "004.table3.lambda2" (paper 004, Table 3); a
// selector picks the entries whose id equals it or starts with it followed by '.', so "004" and
// "004.table3" select groups, and "004.tab" selects nothing (an InputError).
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fitbench::tables {

// Relative deviation beyond which a disagreement is `inconsistent` rather than `deviates`.
inline constexpr double kDeviatesThreshold = 0.10;

enum class Status { kMatch, kDeviates, kInconsistent, kUnreproducible };

// "match", "deviates", "inconsistent" or "unreproducible".
const char* to_string(Status status);

// A closed interval [lower, upper].
struct Interval {
  double lower = 0.0;
  double upper = 0.0;
};

// One printed input of a regeneration.
struct TableInput {
  std::string name;        // e.g. "A2"
  double value = 0.0;      // SI (angles in rad)
  double half_unit = 0.0;  // half a unit of its last printed digit, SI; 0 when exact by definition
  std::string unit;        // SI unit of `value` ("1" for a pure number)
  std::string printed;     // as the paper prints it, e.g. "0.519", "115 µm"
  std::string source;      // where, e.g. "004 Table 2"
};

struct TableEntry {
  std::string id;                    // e.g. "004.table3.lambda2"
  std::string quantity;              // e.g. "λ2 = h2/L2 (cam 2)"
  std::string unit;                  // unit of published, regenerated and the intervals ("1": none)
  std::string published_as_printed;  // e.g. "11.8/26", "57 mm", "about 51°"
  double published = 0.0;
  Interval published_interval;       // from the published number's own rounding
  double regenerated = 0.0;          // the formula at the nominal inputs
  Interval regenerated_interval;     // from the inputs' rounding (see the rule above)
  std::optional<double> deviation;   // (regenerated − published) / |published|; none if published is 0
  Status status = Status::kMatch;
  std::string dominant_input;        // the input whose rounding widens the interval most ("" if none)
  std::vector<TableInput> inputs;
  std::string note;                  // where the inputs come from; for deviates/inconsistent, by how much and why
};

// The status the rule above gives.
Status classify(double published, const Interval& published_interval, double regenerated,
                const Interval& regenerated_interval);

// Every entry, in a fixed order (by paper: 004, 002, 000, 001). Deterministic: no input, no state.
std::vector<TableEntry> regenerate_tables();

// The entries `selector` picks (see above; "" picks all), in their order. Throws
// InputError("tables ID", ...) naming the selector and listing the known ids when it picks none.
std::vector<TableEntry> select_entries(const std::vector<TableEntry>& entries, const std::string& selector);

// {"entries": [...], "summary": {...}, "provenance": {...}}; entry keys in the order of TableEntry
// (id, quantity, unit, published, published_as_printed, published_interval, regenerated,
// regenerated_interval, deviation (null when undefined), status, dominant_input, note, inputs).
// Numbers are rounded to 6 significant digits so that the bytes do not depend on the last bits of
// the platform's libm. `selector` is recorded in the provenance ("" is recorded as "all").
nlohmann::ordered_json to_json(const std::vector<TableEntry>& entries, const std::string& selector);

// The human report: the status rule, one aligned line per entry (id, quantity, unit, published,
// regenerated with its interval, deviation, status), the notes, and a summary count line last.
std::string to_text(const std::vector<TableEntry>& entries);

}  // namespace fitbench::tables
