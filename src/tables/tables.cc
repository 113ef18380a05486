#include "fitbench/constants.h"
#include "fitbench/schema.h"
#include "fitbench/tables/tables.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <sstream>

#include "fitbench/errors.h"
#include "fitbench/models/hydrodynamics.h"
#include "fitbench/models/ipmc.h"
#include "fitbench/models/kinematics.h"
#include "fitbench/version.h"

namespace fitbench::tables {
namespace {

namespace kin = models::kinematics;
namespace hydro = models::hydrodynamics;

constexpr double kDegreesPerRadian = 180.0 / kPi;
constexpr double kFullTurnRad = 2.0 * kPi;
constexpr double kFullTurnDeg = 360.0;
constexpr double kWaterDensity = 1000.0;  // [kg/m³], ρ_w of 000's added mass m_d = ρ_w π W²/4 (eq. 11)
constexpr double kGamma1Real = 1.07;      // Re Γ1, 000 Table II
constexpr double kGamma1Imag = 0.04;      // Im Γ1, 000 Table II
// [m²/s] water at 000's T = 300 K (Table III): η ≈ 0.851 mPa s, ρ ≈ 996.5 kg/m³ (standard water tables).
constexpr double kWaterKinematicViscosity300K = 0.854e-6;
constexpr std::size_t kMaxRoundedInputs = 16;

using Formula = std::function<double(const std::vector<double>&)>;

// A computed value with the spread that the rounding of its inputs allows.
struct Evaluation {
  double nominal = 0.0;
  Interval range;
  std::string dominant;  // the input whose rounding alone moves the value most
};

// `period` > 0 marks an angle: values are unwrapped to within half a period of the nominal one.
Evaluation evaluate(const std::vector<TableInput>& inputs, const Formula& f, double period) {
  std::vector<double> x;
  std::vector<std::size_t> rounded;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    x.push_back(inputs[i].value);
    if (inputs[i].half_unit > 0.0) rounded.push_back(i);
  }
  assert(rounded.size() <= kMaxRoundedInputs);
  Evaluation e;
  e.nominal = f(x);
  const auto near_nominal = [&](double v) { return period > 0.0 ? e.nominal + std::remainder(v - e.nominal, period) : v; };
  e.range = {e.nominal, e.nominal};
  for (std::size_t corner = 0; corner < (std::size_t{1} << rounded.size()); ++corner) {
    std::vector<double> c = x;
    for (std::size_t k = 0; k < rounded.size(); ++k) {
      const TableInput& in = inputs[rounded[k]];
      c[rounded[k]] = in.value + ((corner >> k) & 1 ? in.half_unit : -in.half_unit);
    }
    const double v = near_nominal(f(c));
    e.range.lower = std::min(e.range.lower, v);
    e.range.upper = std::max(e.range.upper, v);
  }
  double widest = 0.0;
  for (std::size_t i : rounded) {
    std::vector<double> up = x, down = x;
    up[i] += inputs[i].half_unit;
    down[i] -= inputs[i].half_unit;
    const double width = std::abs(near_nominal(f(up)) - near_nominal(f(down)));
    if (width > widest) {
      widest = width;
      e.dominant = inputs[i].name;
    }
  }
  return e;
}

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
std::string fmt(double v, int significant = 4, bool keep_zeros = false) {
  char buf[48];
  std::snprintf(buf, sizeof buf, keep_zeros ? "%#.*g" : "%.*g", significant, v);
  std::string s = buf;
  const auto e = s.find('e');
  std::string mantissa = s.substr(0, e), exponent = e == std::string::npos ? "" : s.substr(e + 1);
  if (!mantissa.empty() && mantissa.back() == '.') mantissa.pop_back();
  if (exponent.empty()) return mantissa;
  const bool negative = exponent[0] == '-';
  exponent.erase(0, exponent.find_first_not_of("+-0"));
  return mantissa + "e" + (negative ? "-" : "") + exponent;
}

// A computed value: four significant digits, trailing zeros kept.
std::string fmt_fixed_digits(double v) { return fmt(v, 4, true); }

// A value quoted in a note: three significant digits, trailing zeros kept.
std::string fmt3(double v) { return fmt(v, 3, true); }

std::string percent(double relative) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%+.2f%%", 100.0 * relative);
  return buf;
}

std::string interval_text(const Interval& r, const std::string& unit) {
  return "[" + fmt_fixed_digits(r.lower) + ", " + fmt_fixed_digits(r.upper) + "]" + (unit == "1" ? "" : " " + unit);
}

TableEntry make_entry(const Regeneration& r) {
  TableEntry e;
  e.id = r.id;
  e.quantity = r.quantity;
  e.unit = r.unit;
  e.published_as_printed = r.published_as_printed;
  const Evaluation published = evaluate(r.published_parts, r.published_formula, r.period);
  e.published = published.nominal;
  e.published_interval = published.range;
  const Evaluation regenerated = evaluate(r.inputs, r.formula, r.period);
  e.regenerated = regenerated.nominal;
  e.regenerated_interval = regenerated.range;
  e.dominant_input = regenerated.dominant;
  if (e.published != 0.0) e.deviation = (e.regenerated - e.published) / std::abs(e.published);
  e.status = classify(e.published, e.published_interval, e.regenerated, e.regenerated_interval);
  e.inputs = r.inputs;
  return e;
}

// For a match that the rounding of one coarsely printed input carries: what the rule would give
// with that input exact. "" when the match does not depend on it.
std::string match_dependence(const Regeneration& r, const TableEntry& e) {
  if (e.status != Status::kMatch || e.dominant_input.empty()) return "";
  std::vector<TableInput> exact = r.inputs;
  const TableInput* dominant = nullptr;
  for (TableInput& in : exact) {
    if (in.name == e.dominant_input) {
      in.half_unit = 0.0;
      dominant = &in;
    }
  }
  const Evaluation strict = evaluate(exact, r.formula, r.period);
  const Status s = classify(e.published, e.published_interval, strict.nominal, strict.range);
  if (s == Status::kMatch) return "";
  return " The match rests on the rounding of " + dominant->name + " (printed " + dominant->printed + "): with " +
         dominant->name + " exact the regenerated interval is " + interval_text(strict.range, e.unit) +
         " and the status would be " + to_string(s) + (e.deviation ? " (" + percent(*e.deviation) + ")" : "") + ".";
}

TableInput printed(const std::string& name, double value, double half_unit, const std::string& unit,
                   const std::string& as_printed, const std::string& source) {
  return {name, value, half_unit, unit, as_printed, source};
}

double identity(const std::vector<double>& x) { return x[0]; }
double ratio(const std::vector<double>& x) { return x[0] / x[1]; }

// ---- 004: cam-driven carangiform tail ----------------------------------------------------------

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

// ---- 002: wire-driven tail ----------------------------------------------------------------------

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

// ---- 000: IPMC beam free vibration --------------------------------------------------------------

TableInput omega1_000() { return printed("ω1", 54.0, 0.5, "rad/s", "54 rad/s", "000 §IV-B (from Fig. 8)"); }
TableInput mu_v_000() { return printed("μv", 0.2, 0.05, "kg/m", "0.2 kg/m", "000 Table II"); }

double omega1_eq18(const std::vector<double>& x) {  // C1, L, W, h, Y, μv
  const double second_moment = x[2] * std::pow(2.0 * x[3], 3) / 12.0;  // h is the half thickness (000 §III-C)
  return x[0] * x[0] / (x[1] * x[1]) * std::sqrt(x[4] * second_moment / x[5]);
}

std::vector<TableEntry> paper_000() {
  std::vector<TableEntry> out;
  {
    Regeneration r;
    r.id = "000.table2.xi1";
    r.quantity = "ξ1 = Cv/(2 μv ω1), eq. 19";
    r.unit = "1";
    r.published_as_printed = "0.14";
    r.published_parts = {printed("ξ1", 0.14, 5e-3, "1", "0.14", "000 §IV-B (from Fig. 8)")};
    r.published_formula = identity;
    r.inputs = {printed("Cv", 3.17, 5e-3, "kg/(m s)", "3.17", "000 Table II"), mu_v_000(), omega1_000()};
    r.formula = [](const std::vector<double>& x) { return x[0] / (2.0 * x[1] * x[2]); };
    TableEntry e = make_entry(r);
    e.note = "000 eq. 19 with Table II's Cv, μv and the identified ω1 = 54 rad/s: ξ1 = " + fmt3(e.regenerated) +
             " against the printed 0.14 (" + percent(*e.deviation) + "); the paper obtained Cv from eq. 19 and ξ1 = 0.14, "
             "so this checks its arithmetic." + match_dependence(r, e);
    out.push_back(e);
  }
  {
    Regeneration r;
    r.id = "000.table2.omega1_from_Y";
    r.quantity = "ω1 from Y by eq. 18";
    r.unit = "rad/s";
    r.published_as_printed = "54 rad/s";
    r.published_parts = {omega1_000()};
    r.published_formula = identity;
    r.inputs = {printed("C1", 1.8751, 5e-5, "1", "1.8751", "000 Table II"),
                printed("L", 0.023, 5e-4, "m", "23 mm", "000 Table II"),
                printed("W", 0.015, 5e-4, "m", "15 mm", "000 Table II"),
                printed("h", 115e-6, 5e-7, "m", "115 µm", "000 Table II (half thickness, §III-C)"),
                printed("Y", 2.91e8, 5e5, "Pa", "2.91 × 10^8 Pa", "000 Table II"), mu_v_000()};
    r.formula = omega1_eq18;
    TableEntry e = make_entry(r);
    std::vector<double> x;
    for (const TableInput& in : r.inputs) x.push_back(in.value);
    const double ratio_sq = (e.published / e.regenerated) * (e.published / e.regenerated);
    const double added_mass = kWaterDensity * kPi * x[2] * x[2] / 4.0 * kGamma1Real;
    std::vector<double> full_thickness = x;
    full_thickness[3] = x[3] / 2.0;
    e.note = "000 eq. 18, ω1 = C1²/L² √(Y I/μv) with I = W (2h)³/12 (h is the half thickness) and Table II's C1, L, W, "
             "h, Y, μv: ω1 = " + fmt3(e.regenerated) + " rad/s against the identified 54 rad/s (" + percent(*e.deviation) +
             "), far outside the rounding. The paper says it obtained Y from eq. 18 and ω1 = 54 rad/s; that needs Y ≈ " +
             fmt(x[4] * ratio_sq, 2) + " Pa (not 2.91e8), or μv ≈ " + fmt(x[5] / ratio_sq, 2) +
             " kg/m, less than the added mass alone (ρ_w π W²/4 · Re Γ1 = " + fmt3(added_mass) +
             " kg/m, eq. 11). Reading h as the full thickness makes it worse (ω1 = " +
             fmt3(omega1_eq18(full_thickness)) + " rad/s).";
    out.push_back(e);
  }
  // Γ1 by Sader's function at the identified ω1 (000 eq. 9, §IV-B: "one can pick Re(Γ1) = 1.07 and
  // Im(Γ1) = 0.04"). Re = ρ_w W² ω/(4η) = W² ω/(4ν): 000 prints ν, not η (ρ_w cancels).
  const std::vector<TableInput> sader_inputs = {
      printed("W", 0.015, 5e-4, "m", "15 mm", "000 Table II"), omega1_000(),
      // ν is the textbook value for water at room temperature, not a measurement printed to one
      // digit: exact, like a design dimension (read as ±0.5e-6 it would make Im Γ1 anything from
      // 0.043 to 0.076). The note gives 000's own 300 K water for comparison.
      printed("ν", 1e-6, 0.0, "m^2/s", "10^-6 m²/s",
              "000 §II (kinematic viscosity of water, a conventional value: exact; ρ_w = 1000 kg/m³, Table I)")};
  const auto reynolds_000 = [](const std::vector<double>& x) { return x[0] * x[0] * x[1] / (4.0 * x[2]); };
  const auto gamma1 = [reynolds_000](const std::vector<double>& x) {
    return hydro::hydrodynamic_function_rectangular(reynolds_000(x));
  };
  struct Part {
    std::string suffix, quantity, printed_value;
    double published;
    bool imaginary;
  };
  const Part parts[2] = {{"re", "Re Γ1, Sader's Γ at ω1", "1.07", kGamma1Real, false},
                         {"im", "Im Γ1, Sader's Γ at ω1", "0.04", kGamma1Imag, true}};
  for (const Part& p : parts) {
    Regeneration r;
    r.id = "000.table2.Gamma1_" + p.suffix;
    r.quantity = p.quantity;
    r.unit = "1";
    r.published_as_printed = p.printed_value + " (of 1.07+0.04j)";
    r.published_parts = {printed(p.imaginary ? "Im Γ1" : "Re Γ1", p.published, 5e-3, "1", p.printed_value,
                                 "000 Table II and §IV-B")};
    r.published_formula = identity;
    r.inputs = sader_inputs;
    const bool imaginary = p.imaginary;
    r.formula = [gamma1, imaginary](const std::vector<double>& x) { return imaginary ? gamma1(x).imag() : gamma1(x).real(); };
    TableEntry e = make_entry(r);
    std::vector<double> x;
    for (const TableInput& in : r.inputs) x.push_back(in.value);
    const std::complex<double> g = gamma1(x);
    e.note = "Sader's Γ = Ω(Re) Γ_circ(Re) (000 eq. 9; models::hydrodynamics) at Re = W² ω1/(4ν) = " +
             fmt(reynolds_000(x), 4) + " with Table II's W, the identified ω1 = 54 rad/s and §II's ν = 10^-6 m²/s: Γ1 = " +
             fmt(g.real(), 4) + " + " + fmt(g.imag(), 3) + "j against the printed 1.07 + 0.04j (" +
             (imaginary ? "Im" : "Re") + " part " + percent(*e.deviation) + ").";
    if (imaginary) {
      // Where Sader's Im Γ falls to the printed 0.04 (it decreases with Re above the nominal Re).
      double lo = std::log(reynolds_000(x)), hi = std::log(hydro::kSaderReynoldsMax);
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (hydro::hydrodynamic_function_rectangular(std::exp(mid)).imag() > p.published ? lo : hi) = mid;
      }
      const double re_at_published = std::exp(0.5 * (lo + hi));
      std::vector<double> warm = x;
      warm[2] = kWaterKinematicViscosity300K;
      e.note += " Im Γ = 0.04 needs Re ≈ " + fmt(re_at_published, 2) + ", i.e. ω ≈ " +
                fmt(4.0 * x[2] * re_at_published / (x[0] * x[0]), 2) +
                " rad/s at this W and ν; water at 000's T = 300 K (ν ≈ 0.854e-6 m²/s) gives Im Γ1 = " + fmt3(gamma1(warm).imag()) +
                ", no closer. The paper says it picked Γ1 \"around the natural frequency\" from a simulation of eq. 9 (§IV-B).";
    }
    e.note += match_dependence(r, e);
    out.push_back(e);
  }
  {
    Regeneration r;
    r.id = "000.cutoff_frequency";
    r.quantity = "cutoff frequency ω1/2π";
    r.unit = "Hz";
    r.published_as_printed = "about 8.6 Hz";
    r.published_parts = {printed("f_c", 8.6, 0.05, "Hz", "about 8.6 Hz", "000 §IV-C (Fig. 9a)")};
    r.published_formula = identity;
    r.inputs = {omega1_000()};
    r.formula = [](const std::vector<double>& x) { return x[0] / kFullTurnRad; };
    TableEntry e = make_entry(r);
    const double xi = 0.14;
    e.note = "The paper calls the Bode cutoff of H1 \"consistent with the natural frequency in water\" (000 §IV-C): ω1/2π "
             "with ω1 = 54 rad/s (§IV-B) is " + fmt3(e.regenerated) + " Hz (" + percent(*e.deviation) +
             "). (The damped frequency ω1 √(1−ξ1²)/2π with ξ1 = 0.14 would be " +
             fmt3(e.regenerated * std::sqrt(1.0 - xi * xi)) + " Hz.)";
    out.push_back(e);
  }
  {
    // The −3 dB cutoff of the physics model H1 itself (models/ipmc.h) with Tables II–III, against
    // the paper's "about 8.6 Hz" for its simulated and measured Bode (Fig. 9a). α0 and μv scale
    // |H1| and cancel in the cutoff; every other printed input carries its rounding.
    Regeneration r;
    r.id = "000.fig9a.H1_cutoff";
    r.quantity = "-3 dB cutoff of the model H1(L, jw) with Tables II-III";
    r.unit = "Hz";
    r.published_as_printed = "about 8.6 Hz";
    r.published_parts = {printed("f_c", 8.6, 0.05, "Hz", "about 8.6 Hz", "000 §IV-C (Fig. 9a)")};
    r.published_formula = identity;
    r.inputs = {printed("κe", 2.48e-5, 5e-8, "F/m", "2.48e-5 F/m", "000 Table III"),
                printed("r2", 0.04, 5e-3, "ohm.m", "0.04 Ω·m", "000 Table III"),
                printed("d", 5.39e-9, 5e-12, "m^2/s", "5.39e-9 (printed m/s)", "000 Table III"),
                printed("r1", 210.0, 0.5, "ohm/m", "210 Ω/m", "000 Table III"),
                printed("R_p", 38.0, 0.5, "ohm.m", "38 Ω·m", "000 Table III"),
                printed("T", 300.0, 0.5, "K", "300 K", "000 Table III"),
                printed("C⁻", 1091.0, 0.5, "mol/m^3", "1091 mol/m³", "000 Table III"),
                printed("L", 0.023, 5e-4, "m", "23 mm", "000 Table II"),
                printed("W", 0.015, 5e-4, "m", "15 mm", "000 Table II"),
                printed("h", 115e-6, 5e-7, "m", "115 µm", "000 Table II (half thickness)"),
                omega1_000(),
                printed("ξ1", 0.14, 5e-3, "1", "0.14", "000 §IV-B")};
    const auto response = [](const std::vector<double>& x) {
      models::Observations c;
      c.constants = {{"T", x[5]}, {"C_minus", x[6]}, {"L", x[7]}, {"W", x[8]}, {"h", x[9]}, {"mu_v", 0.2}};
      c.variables = {{"f", {1.0}}, {"component", {1.0}}, {"H", {1.0}}};
      const std::vector<double> p = {x[0], 0.08, x[1], x[2], x[3], x[4], x[10], x[11]};
      return std::make_pair(models::Ipmc::observation(c, 0), p);
    };
    const auto cutoff = [response](const std::vector<double>& x) {
      const auto [row, p] = response(x);
      const auto magnitude = [&row = row, &p = p](double f) { return abs(row.response(p.data(), f).w_per_V); };
      return models::ipmc_detail::cutoff_frequency_hz(magnitude, magnitude(1e-4), 1e-3, 1e3);
    };
    r.formula = cutoff;
    TableEntry e = make_entry(r);
    std::vector<double> x;
    for (const TableInput& in : r.inputs) x.push_back(in.value);
    const auto [row, p] = response(x);
    const double omega_c = kFullTurnRad * e.regenerated;
    const auto el = models::ipmc_detail::electrical(p.data(), row.beam);
    const auto electrical = models::ipmc::electrical_response(el, row.beam.geometry, omega_c);
    const models::Complex<double> r2_theta = p[2] * electrical.theta_S_m;
    const auto magnitude = [&row = row, &p = p](double f) { return abs(row.response(p.data(), f).w_per_V); };
    e.note = "The physics model H1 (000 eqs. 14-31 as corrected in notes/models.md §4; models/ipmc.h) with Tables II-III, "
             "ω1 = 54 rad/s and ξ1 = 0.14 falls to 1/√2 of its static value at " + fmt3(e.regenerated) + " Hz (" +
             percent(*e.deviation) + "), far below the 8.6 Hz the paper reports for Fig. 9a. What rolls it off is the "
             "electrode resistance: at that frequency |r2 θ| = " + fmt3(abs(r2_theta)) +
             " in the factor 1/(1 + r2 θ) of the moment (eq. 21); at 8.6 Hz |H1| is " +
             fmt3(magnitude(8.6) / magnitude(1e-4)) + " of its static value, the resonance a small bump on the roll-off. "
             "A cutoff near ω1/2π needs |r2 θ| ≪ 1 up to 8.6 Hz, i.e. r2 (or κe) over an order of magnitude below Table III.";
    e.note += match_dependence(r, e);
    out.push_back(e);
  }
  return out;
}

// ---- 001: IPMC fish thrust and drag -------------------------------------------------------------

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

std::string known_ids(const std::vector<TableEntry>& entries) {
  std::string s;
  for (const TableEntry& e : entries) s += (s.empty() ? "" : ", ") + e.id;
  return s;
}

bool selects(const std::string& selector, const std::string& id) {
  return selector.empty() || id == selector || (id.size() > selector.size() && id.compare(0, selector.size(), selector) == 0 &&
                                                id[selector.size()] == '.');
}

double round6(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  const double r = std::strtod(buf, nullptr);
  return r == 0.0 ? 0.0 : r;
}

// Display width in code points (UTF-8 continuation bytes do not count).
std::size_t width(const std::string& s) {
  return static_cast<std::size_t>(
      std::count_if(s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

std::string pad(const std::string& s, std::size_t w) { return s + std::string(w > width(s) ? w - width(s) : 0, ' '); }

const char* const kStatusRule =
    "published and input numbers carry half a unit of their last printed digit; the regenerated interval spans the "
    "formula at every corner of the inputs' rounding box. match: the regenerated and published intervals overlap; "
    "deviates: they do not, and |regenerated - published| / |published| <= kDeviatesThreshold; inconsistent: beyond "
    "it (or any disagreement beyond rounding when the published value is 0)";

}  // namespace

const char* to_string(Status status) {
  switch (status) {
    case Status::kMatch: return "match";
    case Status::kDeviates: return "deviates";
    case Status::kInconsistent: return "inconsistent";
  }
  return "inconsistent";
}

Status classify(double published, const Interval& published_interval, double regenerated,
                const Interval& regenerated_interval) {
  if (regenerated_interval.lower <= published_interval.upper && published_interval.lower <= regenerated_interval.upper) {
    return Status::kMatch;
  }
  if (published == 0.0) return Status::kInconsistent;
  return std::abs(regenerated - published) / std::abs(published) <= kDeviatesThreshold ? Status::kDeviates
                                                                                       : Status::kInconsistent;
}

std::vector<TableEntry> regenerate_tables() {
  std::vector<TableEntry> all;
  for (auto&& part : {paper_004(), paper_002(), paper_000(), paper_001()}) all.insert(all.end(), part.begin(), part.end());
  return all;
}

std::vector<TableEntry> select_entries(const std::vector<TableEntry>& entries, const std::string& selector) {
  std::vector<TableEntry> picked;
  for (const TableEntry& e : entries) {
    if (selects(selector, e.id)) picked.push_back(e);
  }
  if (picked.empty()) {
    throw InputError("tables ID", "unknown id '" + selector + "': give an id or a prefix ending at a '.' (known ids: " +
                                      known_ids(entries) + ")");
  }
  return picked;
}

nlohmann::ordered_json to_json(const std::vector<TableEntry>& entries, const std::string& selector) {
  nlohmann::ordered_json j;
  stamp_schema(j, kTablesSchema);
  j["entries"] = nlohmann::ordered_json::array();
  int counts[3] = {0, 0, 0};
  for (const TableEntry& e : entries) {
    ++counts[static_cast<int>(e.status)];
    nlohmann::ordered_json ej;
    ej["id"] = e.id;
    ej["quantity"] = e.quantity;
    ej["unit"] = e.unit;
    ej["published"] = round6(e.published);
    ej["published_as_printed"] = e.published_as_printed;
    ej["published_interval"] = {round6(e.published_interval.lower), round6(e.published_interval.upper)};
    ej["regenerated"] = round6(e.regenerated);
    ej["regenerated_interval"] = {round6(e.regenerated_interval.lower), round6(e.regenerated_interval.upper)};
    ej["deviation"] = e.deviation ? nlohmann::ordered_json(round6(*e.deviation)) : nlohmann::ordered_json(nullptr);
    ej["status"] = to_string(e.status);
    ej["dominant_input"] = e.dominant_input;
    ej["note"] = e.note;
    ej["inputs"] = nlohmann::ordered_json::array();
    for (const TableInput& in : e.inputs) {
      ej["inputs"].push_back({{"name", in.name}, {"value", round6(in.value)}, {"half_unit", round6(in.half_unit)},
                              {"unit", in.unit}, {"printed", in.printed}, {"source", in.source}});
    }
    j["entries"].push_back(ej);
  }
  j["summary"] = {{"total", entries.size()}, {"match", counts[0]}, {"deviates", counts[1]}, {"inconsistent", counts[2]}};
  j["provenance"] = {
      {"tool", "fitbench tables"},
      {"version", kVersion},
      {"selection", selector.empty() ? "all" : selector},
      {"status_rule", kStatusRule},
      {"deviates_threshold", kDeviatesThreshold},
      {"deviation", "(regenerated - published) / |published|, at the nominal inputs; null when published is 0"},
      {"numbers", "rounded to 6 significant digits; inputs in SI (angles in rad), entries in their stated unit"},
      {"sources",
       {{"000", "Chen, Shatara, Tan 2010, IPMC-propelled robotic fish (seeds/000_8b5c807eb13ca80c.txt)"},
        {"001", "Wang et al. 2012, thrust efficiency of an IPMC fish (seeds/001_b04577dddd659644.txt)"},
        {"002", "Ai et al., wire-driven robotic fish (seeds/002_a07d8119925b0d20.txt)"},
        {"004", "carangiform robot with cam-joint transmission (seeds/004_124bd2ddbe59c26e.txt)"},
        {"checked_values", "notes/models.md §1, §2, §3, §5"}}}};
  return j;
}

std::string to_text(const std::vector<TableEntry>& entries) {
  std::ostringstream o;
  o << "fitbench tables: published numbers against their regeneration from each paper's printed inputs\n";
  o << "Status rule: " << kStatusRule << " (kDeviatesThreshold = " << fmt(100.0 * kDeviatesThreshold) << "%).\n\n";
  std::size_t w_id = 0, w_q = 0, w_u = 0, w_p = 0, w_r = 0, w_i = 0, w_d = 0;
  struct Row {
    std::string id, quantity, unit, published, regenerated, interval, deviation, status;
  };
  std::vector<Row> rows;
  for (const TableEntry& e : entries) {
    Row r{e.id,
          e.quantity,
          "[" + e.unit + "]",
          fmt(e.published),
          fmt_fixed_digits(e.regenerated),
          "[" + fmt_fixed_digits(e.regenerated_interval.lower) + ", " + fmt_fixed_digits(e.regenerated_interval.upper) + "]",
          e.deviation ? percent(*e.deviation) : "n/a",
          to_string(e.status)};
    w_id = std::max(w_id, width(r.id));
    w_q = std::max(w_q, width(r.quantity));
    w_u = std::max(w_u, width(r.unit));
    w_p = std::max(w_p, width(r.published));
    w_r = std::max(w_r, width(r.regenerated));
    w_i = std::max(w_i, width(r.interval));
    w_d = std::max(w_d, width(r.deviation));
    rows.push_back(r);
  }
  const std::string gap = "  ";
  for (const Row& r : rows) {
    o << pad(r.id, w_id) << gap << pad(r.quantity, w_q) << gap << pad(r.unit, w_u) << gap << "published " << pad(r.published, w_p)
      << gap << "regenerated " << pad(r.regenerated, w_r) << gap << pad(r.interval, w_i) << gap
      << std::string(w_d - width(r.deviation), ' ') << r.deviation << gap << r.status << "\n";
  }
  o << "\nNotes:\n";
  int counts[3] = {0, 0, 0};
  for (const TableEntry& e : entries) {
    ++counts[static_cast<int>(e.status)];
    o << "  " << e.id << ": " << e.note << "\n";
  }
  o << "\n" << entries.size() << " entries: " << counts[0] << " match, " << counts[1] << " deviates, " << counts[2]
    << " inconsistent\n";
  return o.str();
}

}  // namespace fitbench::tables
