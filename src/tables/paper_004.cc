// `fitbench tables`: the entries of paper 004 (cam-driven carangiform tail).
#include "regeneration.h"

#include <cmath>
#include <string>
#include <vector>

#include "fitbench/models/kinematics.h"

namespace fitbench::tables::detail {
namespace {

namespace kin = models::kinematics;

constexpr double kFullTurnDeg = 360.0;

const char* const k004Table2 = "004 Table 2";

TableInput a004(int j, double value) {
  return printed("A" + std::to_string(j), value, 5e-4, "rad", fmt(value), k004Table2);
}
TableInput delta004(int j, double value) {
  if (j == 1) return printed("Δ1", 0.0, 0.0, "rad", "0", "004 Table 2 (reference phase: exact by eq. 11)");
  return printed("Δ" + std::to_string(j), value, 5e-3, "rad", fmt(value), k004Table2);
}

// 004 Table 2 in the order A1, A2, A3, Δ1, Δ2, Δ3.
std::vector<TableInput> table2_004() {
  return {a004(1, 0.074), a004(2, 0.519), a004(3, 0.585), delta004(1, 0.0), delta004(2, -0.49), delta004(3, -1.33)};
}

std::vector<kin::Harmonic> links_004(const std::vector<double>& x) {
  return {{x[0], x[3]}, {x[1], x[4]}, {x[2], x[5]}};
}

TableInput link_length_004() {
  return printed("d", 0.1, 5e-4, "m", "100 mm", "004 §3.2 (after eq. 17) and §2.1");
}

}  // namespace

std::vector<TableEntry> paper_004() {
  std::vector<TableEntry> out;
  // Table 3: h_j/L_j [mm/mm] and δ_j [rad], printed.
  struct Cam {
    double h_mm, half_h_mm, l_mm, half_l_mm;
    std::string h_text, l_text;
    double delta, half_delta;
    std::string delta_text;
  };
  const Cam cams[3] = {{4, 0.5, 54, 0.5, "4", "54", 0.0, 0.0, "0"},
                       {11.8, 0.05, 26, 0.5, "11.8", "26", -0.57, 5e-3, "-0.57"},
                       {6.3, 0.05, 14, 0.5, "6.3", "14", -2.35, 5e-3, "-2.35"}};
  const std::string chain =
      "004 Table 2 (A, Δ) through the exact phasor chain λj e^{iδj} = Aj e^{iΔj} − A(j−1) e^{iΔ(j−1)} "
      "(kinematics::cam_from_link_harmonics); published: 004 Table 3";
  for (int j = 1; j <= 3; ++j) {
    const Cam& c = cams[j - 1];
    const std::string n = std::to_string(j);
    Regeneration lambda;
    lambda.id = "004.table3.lambda" + n;
    lambda.quantity = "λ" + n + " = h" + n + "/L" + n + " (cam " + n + ")";
    lambda.unit = "1";
    lambda.published_as_printed = c.h_text + "/" + c.l_text;
    lambda.published_parts = {printed("h" + n, c.h_mm * 1e-3, c.half_h_mm * 1e-3, "m", c.h_text + " mm", "004 Table 3"),
                              printed("L" + n, c.l_mm * 1e-3, c.half_l_mm * 1e-3, "m", c.l_text + " mm", "004 Table 3")};
    lambda.published_formula = ratio;
    lambda.inputs = table2_004();
    lambda.formula = [j](const std::vector<double>& x) { return kin::cam_from_link_harmonics(links_004(x))[j - 1].amplitude; };
    TableEntry e = make_entry(lambda);
    e.note = chain + " h" + n + "/L" + n + " = " + lambda.published_as_printed + " mm/mm.";
    out.push_back(e);
  }
  for (int j = 1; j <= 3; ++j) {
    const Cam& c = cams[j - 1];
    const std::string n = std::to_string(j);
    Regeneration delta;
    delta.id = "004.table3.delta" + n;
    delta.quantity = "δ" + n + ", cam " + n + " initial rotation";
    delta.unit = "rad";
    delta.published_as_printed = c.delta_text;
    delta.published_parts = {printed("δ" + n, c.delta, c.half_delta, "rad", c.delta_text,
                                     j == 1 ? "004 Table 3 (exact: δ1 = Δ1 = 0, eq. 11)" : "004 Table 3")};
    delta.published_formula = identity;
    delta.inputs = table2_004();
    delta.formula = [j](const std::vector<double>& x) { return kin::cam_from_link_harmonics(links_004(x))[j - 1].phase_rad; };
    delta.period = kFullTurnRad;
    TableEntry e = make_entry(delta);
    e.note = chain + ".";
    out.push_back(e);
  }

  // Eq. 17: heave of the joint after link 2, and the pitch (p3) – heave phase.
  const auto heave_inputs = [](bool with_pitch) {
    const std::vector<TableInput> t = table2_004();
    std::vector<TableInput> in = {t[0], t[1], t[3], t[4], link_length_004()};
    if (with_pitch) in.push_back(t[5]);
    return in;
  };
  const auto heave = [](const std::vector<double>& x) {
    return kin::heave_fundamental({{x[0], x[2]}, {x[1], x[3]}}, 2, x[4]);
  };
  const std::string heave_source =
      "004 eq. 17, y2 = d sin p1 + d sin p2 with the exact sines, fundamental harmonic "
      "(kinematics::heave_fundamental, n = 2), Table 2's A1, A2, Δ2 and link length d = 100 mm (§2.1); published: "
      "004 §3.2 text after eq. 17";
  {
    Regeneration r;
    r.id = "004.eq17.heave_amplitude";
    r.quantity = "Y0, fin-joint heave amplitude";
    r.unit = "m";
    r.published_as_printed = "57 mm";
    r.published_parts = {printed("Y0", 0.057, 5e-4, "m", "57 mm", "004 §3.2")};
    r.published_formula = identity;
    r.inputs = heave_inputs(false);
    r.formula = [heave](const std::vector<double>& x) { return heave(x).amplitude; };
    TableEntry e = make_entry(r);
    e.note = heave_source + ".";
    out.push_back(e);
  }
  {
    Regeneration r;
    r.id = "004.eq17.heave_phase";
    r.quantity = "Δy, heave phase";
    r.unit = "rad";
    r.published_as_printed = "-0.43";
    r.published_parts = {printed("Δy", -0.43, 5e-3, "rad", "-0.43", "004 §3.2")};
    r.published_formula = identity;
    r.inputs = heave_inputs(false);
    r.formula = [heave](const std::vector<double>& x) { return heave(x).phase_rad; };
    r.period = kFullTurnRad;
    TableEntry e = make_entry(r);
    e.note = heave_source + ".";
    out.push_back(e);
  }
  {
    Regeneration r;
    r.id = "004.pitch_heave_phase";
    r.quantity = "Λ, pitch–heave phase";
    r.unit = "deg";
    r.published_as_printed = "about 51°";
    r.published_parts = {printed("Λ", 51.0, 0.5, "deg", "about 51 degrees", "004 §3.2")};
    r.published_formula = identity;
    r.inputs = heave_inputs(true);
    r.formula = [heave](const std::vector<double>& x) { return (heave(x).phase_rad - x[5]) * kDegreesPerRadian; };
    r.period = kFullTurnDeg;
    TableEntry e = make_entry(r);
    e.note = "Λ = Δy − Δ3: the heave phase of eq. 17 (as in 004.eq17.heave_phase) minus the pitch phase, pitch being "
             "link 3's angle p3 = A3 sin(2πft + Δ3) (eq. 9, Table 2); published: 004 §3.2 (\"about 51 degrees\", read as "
             "51 ± 0.5°).";
    out.push_back(e);
  }

  // The closed forms printed as eq. 14 (λ2² and tan δ2; δ3 in eq. 16 builds on them).
  const std::vector<TableInput> t = table2_004();
  const TableInput lambda1 = printed("λ1", 0.074, 5e-4, "1", "0.074", "λ1 ≈ A1 (004 eq. 11, Table 2)");
  const std::vector<TableInput> eq14_inputs = {lambda1, t[1], t[4]};
  const std::string eq14_read =
      "Read in 004 §3.1 (the OCR of eqs. 12–16 is legible): eq. 14 prints tan δ2 ≈ A2 cos Δ2 / (λ1 − A2 sin Δ2) and "
      "λ2² ≈ A2² + λ1² − 2 A2 λ1 sin Δ2, which follow from eq. 13 (λ2 cos δ2 ≈ A2 sin Δ2 − λ1, λ2 sin δ2 ≈ −A2 cos Δ2); "
      "eq. 16 gives δ3, λ3 from them the same way.";
  const std::string eq14_why =
      " Why: eq. 12 expands p1 as λ1 cos ωt (the cam law, eq. 10) while eq. 9 has p1 = A1 sin ωt, so link 1 is "
      "subtracted in quadrature; subtracting it in phase (the phasor chain) reproduces Table 3.";
  {
    Regeneration r;
    r.id = "004.eq14.lambda2";
    r.quantity = "λ2 by the printed eq. 14";
    r.unit = "1";
    r.published_as_printed = "11.8/26";
    r.published_parts = {printed("h2", 0.0118, 5e-5, "m", "11.8 mm", "004 Table 3"),
                         printed("L2", 0.026, 5e-4, "m", "26 mm", "004 Table 3")};
    r.published_formula = ratio;
    r.inputs = eq14_inputs;
    r.formula = [](const std::vector<double>& x) {
      return std::sqrt(x[1] * x[1] + x[0] * x[0] - 2.0 * x[1] * x[0] * std::sin(x[2]));
    };
    TableEntry e = make_entry(r);
    e.note = eq14_read + " Evaluated with Table 2's λ1 = A1, A2, Δ2 it gives λ2 = " + fmt3(e.regenerated) +
             " against Table 3's h2/L2 = 11.8/26 = " + fmt(e.published) + " (" + percent(*e.deviation) +
             "): the paper's closed form contradicts its own Table 3, which the phasor chain reproduces "
             "(004.table3.lambda2)." + eq14_why;
    out.push_back(e);
  }
  {
    Regeneration r;
    r.id = "004.eq14.delta2";
    r.quantity = "δ2 by the printed tan δ2 form";
    r.unit = "rad";
    r.published_as_printed = "-0.57";
    r.published_parts = {printed("δ2", -0.57, 5e-3, "rad", "-0.57", "004 Table 3")};
    r.published_formula = identity;
    r.inputs = eq14_inputs;
    r.formula = [](const std::vector<double>& x) { return std::atan(x[1] * std::cos(x[2]) / (x[0] - x[1] * std::sin(x[2]))); };
    r.period = kFullTurnRad;
    TableEntry e = make_entry(r);
    const double quadrant = std::atan2(-t[1].value * std::cos(t[4].value), t[1].value * std::sin(t[4].value) - lambda1.value);
    e.note = eq14_read + " The tan δ2 form is the first row of eq. 14 (eq. 16 is its δ3 analogue, fed by this δ2). Its principal value is δ2 = " + fmt3(e.regenerated) +
             " rad against Table 3's −0.57 (" + percent(*e.deviation) + "); taking the quadrant from the signs of eq. 13 "
             "gives " + fmt3(quadrant) + " rad, no closer. The phasor chain gives −0.567 (004.table3.delta2)." + eq14_why;
    out.push_back(e);
  }
  return out;
}

}  // namespace fitbench::tables::detail
