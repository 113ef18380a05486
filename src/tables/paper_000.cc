// `fitbench tables`: the entries of paper 000 (IPMC beam free vibration: Chen, Shatara, Tan 2010).
#include "regeneration.h"

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "fitbench/models/hydrodynamics.h"
#include "fitbench/models/ipmc.h"

namespace fitbench::tables::detail {
namespace {

namespace hydro = models::hydrodynamics;

constexpr double kWaterDensity = 1000.0;  // [kg/m³], ρ_w of 000's added mass m_d = ρ_w π W²/4 (eq. 11)
constexpr double kGamma1Real = 1.07;      // Re Γ1, 000 Table II
constexpr double kGamma1Imag = 0.04;      // Im Γ1, 000 Table II
// [m²/s] water at 000's T = 300 K (Table III): η ≈ 0.851 mPa s, ρ ≈ 996.5 kg/m³ (standard water tables).
constexpr double kWaterKinematicViscosity300K = 0.854e-6;

TableInput omega1_000() { return printed("ω1", 54.0, 0.5, "rad/s", "54 rad/s", "000 §IV-B (from Fig. 8)"); }
TableInput mu_v_000() { return printed("μv", 0.2, 0.05, "kg/m", "0.2 kg/m", "000 Table II"); }

double omega1_eq18(const std::vector<double>& x) {  // C1, L, W, h, Y, μv
  const double second_moment = x[2] * std::pow(2.0 * x[3], 3) / 12.0;  // h is the half thickness (000 §III-C)
  return x[0] * x[0] / (x[1] * x[1]) * std::sqrt(x[4] * second_moment / x[5]);
}

}  // namespace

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

}  // namespace fitbench::tables::detail
