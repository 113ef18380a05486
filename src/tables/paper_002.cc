// `fitbench tables`: the entries of paper 002 (wire-driven tail: Ai et al.).
#include "regeneration.h"

#include <string>
#include <vector>

#include <cmath>
#include <limits>

#include "fitbench/models/kinematics.h"
#include "fitbench/models/swimmer.h"

namespace fitbench::tables::detail {

namespace kin = models::kinematics;

namespace {

// What 002 leaves out, for every entry of its Table 4 and §4.3 (../shared/notes/hydro.md).
const char* const kTable4Missing =
    "002 prints neither the 22 measured speeds (Fig. 10a only plots them) nor the per-link force formulas, their "
    "reference areas, the cross-section sizes, how theta is spread over the ten joints, the pectoral-fin "
    "coefficients or the differential-evolution settings; fitbench's swimmer model makes each of these a named "
    "constant of its card (README, 'The swimmer model'), but no choice recovers the paper's data.";

TableEntry unreproducible(const std::string& id, const std::string& quantity, const std::string& unit, double value,
                          double half_unit, const std::string& as_printed, const std::string& source,
                          const std::string& note) {
  TableEntry e;
  e.id = id;
  e.quantity = quantity;
  e.unit = unit;
  e.published_as_printed = as_printed;
  e.published = value;
  e.published_interval = {value - half_unit, value + half_unit};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  e.regenerated = nan;
  e.regenerated_interval = {nan, nan};
  e.status = Status::kUnreproducible;
  e.inputs = {printed(quantity, value, half_unit, unit, as_printed, source)};
  e.note = note;
  return e;
}

// The swimmer model at Table 4's λ* with the shipped cards' choices, at Fig. 9's two operating points.
std::string speeds_at_published_coefficients() {
  const double lambda[15] = {1.90292, 1.89993, 0.83232, 1.04443, 0.19207, 1.54479, 1.59628, 1.04258,
                             1.98965, 4.76729, 0.96113, 0.59210, 0.36402, 0.65396, 0.69602};
  models::Observations data;
  data.constants = models::Swimmer::example_constants();
  std::string out;
  const struct {
    double d, a, w;
    const char* where;
  } points[2] = {{0.07, 0.0401, 3.6, "d1 = 0.07 m, w = 3.6 rad/s (Fig. 9a)"},
                 {0.10, 0.0325, 4.1, "d2 = 0.1 m, w = 4.1 rad/s (Fig. 9b)"}};
  for (const auto& pt : points) {
    models::swimmer::SteadyState steady;
    const auto op = models::Swimmer::operating_point(data, pt.d, pt.a, pt.w);
    const bool ok = models::swimmer::steady_state(*op, models::swimmer::coefficients_from(lambda), steady);
    out += (out.empty() ? "" : "; ") + std::string(pt.where) + ": " +
           (ok ? fmt3(steady.outputs.speed) + " m/s" : std::string("no steady state"));
  }
  return out;
}

std::vector<TableEntry> table4_entries() {
  std::vector<TableEntry> out;
  const char* groups[5] = {"0", "1-3", "4-6", "7-9", "10"};
  const char* kinds[3] = {"m", "d", "f"};
  const char* printed_values[15] = {"1.90292", "1.89993", "0.83232", "1.04443", "0.19207",
                                    "1.54479", "1.59628", "1.04258", "1.98965", "4.76729",
                                    "0.96113", "0.59210", "0.36402", "0.65396", "0.69602"};
  for (int k = 0; k < 3; ++k) {
    for (int g = 0; g < 5; ++g) {
      const char* text = printed_values[5 * k + g];
      const std::string name = std::string("c_") + kinds[k] + "," + groups[g];
      std::string id = std::string("002.table4.c_") + kinds[k] + "_" + groups[g];
      for (char& c : id) c = c == '-' ? '_' : c;
      out.push_back(unreproducible(id, name + " (identified, lambda*)", "1", std::stod(text), 5e-6, text,
                                   "002 Table 4", kTable4Missing));
    }
  }
  const std::string speeds =
      " For comparison, the swimmer model at Table 4's lambda* with the shipped cards' choices swims at " +
      speeds_at_published_coefficients() + "; 002 prints no number for either point.";
  out.push_back(unreproducible("002.sec4_3.mae", "MAE of the 22 simulated against measured speeds", "m/s", 0.0224, 5e-5,
                               "0.0224 m/s", "002 §4.3", std::string(kTable4Missing) + speeds));
  out.push_back(unreproducible("002.sec4_3.rmse", "RMSE of the 22 simulated against measured speeds", "m/s", 0.0282,
                               5e-5, "0.0282 m/s", "002 §4.3", kTable4Missing));
  return out;
}

}  // namespace

std::vector<TableEntry> paper_002() {
  std::vector<TableEntry> out;
  struct Side {
    std::string id, quantity, published_text, a_name, a_text, d_name, d_text;
    double published, a, d, half_d;
  };
  const Side sides[2] = {
      {"002.table2.theta_max_small", "θmax, motor forward (a1, d1)", "30°", "a1", "0.0401 m", "d1", "0.07 m", 30.0,
       0.0401, 0.07, 0.0},
      {"002.table2.theta_max_large", "θmax, motor reverse (a2, d2)", "53°", "a2", "0.0325 m", "d2", "0.1 m", 53.0,
       0.0325, 0.1, 0.0}};
  // d1, d2 are design dimensions of the tail (wire anchor distances 70 mm and 100 mm, like 004's
  // 100 mm links): exact, not measurements rounded to their printed digits (0.1 m read as ±50 mm
  // would make any θmax between 26° and 77° a match).
  for (const Side& s : sides) {
    Regeneration r;
    r.id = s.id;
    r.quantity = s.quantity;
    r.unit = "deg";
    r.published_as_printed = s.published_text;
    r.published_parts = {printed("θmax", s.published, 0.5, "deg", s.published_text, "002 §4.1 text after Table 2")};
    r.published_formula = identity;
    r.inputs = {printed(s.a_name, s.a, 5e-5, "m", s.a_text, "002 Table 2"),
                printed("ε", 0.1309, 5e-5, "rad", "0.1309", "002 Table 2"),
                printed(s.d_name, s.d, s.half_d, "m", s.d_text, "002 Table 2 (a design dimension: exact)")};
    r.formula = [](const std::vector<double>& x) {
      return kin::wire_tail_amplitude_rad(x[0], x[1], x[2]) * kDegreesPerRadian;
    };
    TableEntry e = make_entry(r);
    e.note = "θmax = k = cos ε (d − (√2/2) d) / a, 002 eq. 32 inverted (kinematics::wire_tail_amplitude_rad), with "
             "Table 2's " + s.a_name + ", ε, " + s.d_name + ": k = " + fmt3(e.regenerated / kDegreesPerRadian) + " rad = " +
             fmt3(e.regenerated) + "° against the printed " + s.published_text + " (" + percent(*e.deviation) + ")." +
             match_dependence(r, e);
    out.push_back(e);
  }
  for (TableEntry& e : table4_entries()) out.push_back(std::move(e));
  return out;
}

}  // namespace fitbench::tables::detail
