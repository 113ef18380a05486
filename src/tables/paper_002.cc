// `fitbench tables`: the entries of paper 002 (wire-driven tail: Ai et al.).
#include "regeneration.h"

#include <string>
#include <vector>

#include "fitbench/models/kinematics.h"

namespace fitbench::tables::detail {

namespace kin = models::kinematics;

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
  return out;
}

}  // namespace fitbench::tables::detail
