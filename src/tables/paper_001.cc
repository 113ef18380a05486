// `fitbench tables`: the entries of paper 001 (IPMC fish thrust and drag: Wang et al. 2012).
#include "regeneration.h"

#include <string>
#include <vector>

namespace fitbench::tables::detail {

std::vector<TableEntry> paper_001() {
  Regeneration r;
  r.id = "001.thrust_drag_balance";
  r.quantity = "thrust = drag ½ ρ C_D S U²";
  r.unit = "N";
  r.published_as_printed = "0.0253 N";
  r.published_parts = {printed("T", 0.0253, 5e-5, "N", "0.0253 N", "001 abstract and §5.3 (maximum thrust, at 1.2 Hz)")};
  r.published_formula = identity;
  r.inputs = {printed("ρ", 1000.0, 0.5, "kg/m^3", "1000 kg/m³", "001 Table 4"),
              printed("C_D", 0.046, 5e-4, "1", "0.046", "001 Table 4"),
              printed("S", 0.0173, 5e-5, "m^2", "0.0173 m²", "001 Table 4"),
              printed("U", 0.021, 5e-4, "m/s", "0.021 m/s", "001 abstract (maximum self-propelled speed, at 1.5 Hz)")};
  r.formula = [](const std::vector<double>& x) { return 0.5 * x[0] * x[1] * x[2] * x[3] * x[3]; };
  TableEntry e = make_entry(r);
  const double rho = r.inputs[0].value, u = r.inputs[3].value;
  e.note = "001 measured the thrust as the drag at the self-propelled speed (§5.3: towed at U with T = 0, then the drag "
           "F_D at U with the IPMC off), so thrust = ½ ρ C_D S U² (eq. 18) with Table 4's S, C_D, ρ. The paper prints no "
           "speed at 1.2 Hz; its only printed speed is the maximum, 0.021 m/s at 1.5 Hz (Fig. 8 spans 0.015–0.022 m/s), "
           "so this drag is an upper bound: " + fmt3(e.regenerated) + " N (" + percent(*e.deviation) + "), " +
           fmt3(e.published / e.regenerated) + "× below the reported 0.0253 N. Balancing 0.0253 N at 0.021 m/s needs C_D S ≈ " +
           fmt(2.0 * e.published / (rho * u * u), 2) + " m², against Table 4's " + fmt3(r.inputs[1].value * r.inputs[2].value) +
           " m². Unverified hint: 001 §5.1's lever amplifies the fish's force 100× at the sensor, and 0.0253 N / 100 = "
           "2.5e-4 N is within 1.5× of this drag.";
  return {e};
}

}  // namespace fitbench::tables::detail
