#pragma once
// Model `ipmc_fin`: frequency response of a hybrid tail — an IPMC beam with a rigid passive fin —
// in water, fin-tip displacement per volt (000 §III-C-2, eqs. 33–48; physics in ipmc_physics.h,
// Bode data in bode.h).
//
//     H3(L1, jω) = H2(L0) + D H2d(L0),   (H2, H2d) from the 2×2 solve of 000 eqs. 40–47:
//     the IPMC-alone response at L0 loaded by the fin's fluid force −(π/4) ρ s² b(z)² conj(Γ2) w(z)
//     on L0 ≤ z ≤ L1, with b(z) linear from b0 to b1 and w(z) = w(L0) + w'(L0)(z − L0).
//
// Variables: as `ipmc` (f [Hz]; channels mag [m/V] or dB(m/V), phase [rad]), measured at the FIN tip.
// Parameters: those of `ipmc` (0–7: kappa_e, alpha0, r2 free; d, r1, R_p, omega1, zeta1 fixed), then
//   8  Gamma2_re  Re Γ2, the fin's hydrodynamic function   [1]  default 1.0, bounds [0, 50]  free
//   9  Gamma2_im  Im Γ2 (≥ 0: the fluid dissipates)        [1]  default 0.1, bounds [0, 50]  free
// Γ2 is taken constant over the band (000 identifies it per tail, Fig. 11); Sader's convention as for
// Γ1 (hydrodynamics.h), so in the Laplace form the load uses conj(Γ2). Γ2 differs from tail to tail:
// in a joint fit of several tails it is per experiment, the IPMC's parameters shared.
//
// Constants: those of `ipmc` (L, W, h, T, C_minus; mu_v or mu_m with rho, eta), and
//   L0 [m] where the fin starts (z from the clamp), L1 [m] the fin tip (L1 > L0; 000 Table IV gives
//   D = L1 − L0), b0, b1 [m] the fin's width at L0 and L1, rho [kg/m^3] the fluid density (required).
#include <cstddef>
#include <vector>

#include "fitbench/models/ipmc.h"

namespace fitbench::models {

struct IpmcFin {
  static constexpr int kNumParameters = 10;

  double f_hz;
  int component;
  double observed;
  ipmc_detail::BeamConstants beam;
  ipmc::FinGeometry fin;
  double rho_kg_m3;

  template <typename T>
  ipmc::TipResponse<T> response(const T* p, double f) const {
    if (!ipmc_detail::in_domain(p, beam)) return ipmc_detail::undefined_response<T>();
    const ipmc::FirstMode<T> mode{p[6], p[7], beam.virtual_mass(p[6])};
    const Complex<T> gamma2{p[8], p[9]};
    return ipmc::hybrid_tail_response(ipmc_detail::electrical(p, beam), beam.geometry, mode, fin, gamma2, rho_kg_m3,
                                      2.0 * ipmc::kPi * f);
  }

  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    return bode::residual(response(p, f_hz).w_per_V, component, observed, residual);
  }

  static ModelSpec spec() {
    ModelSpec s;
    s.name = "ipmc_fin";
    s.title = "IPMC hybrid tail (passive fin) in water: Bode response of the fin-tip displacement per volt";
    s.equation = "H3(L1,jw) = H2(L0) + (L1-L0) H2d(L0), 2x2 solve of the fin loading -(pi/4) rho s^2 b^2 conj(Gamma2) w";
    s.reference = "000 sec. III-C-2, eqs. 33-48 (notes/models.md sec. 4)";
    bode::declare_bode_data(s, "at the fin tip");
    s.parameters = ipmc_detail::actuator_parameters();
    s.parameters.push_back({"Gamma2_re", "1", 1.0, 0.0, 50.0, "real part of the fin's hydrodynamic function"});
    s.parameters.push_back({"Gamma2_im", "1", 0.1, 0.0, 50.0, "imaginary part of the fin's hydrodynamic function (>= 0)"});
    s.parameters[8].per_experiment = s.parameters[9].per_experiment = true;
    s.constants = ipmc_detail::beam_constants();
    for (auto& c : s.constants) {
      if (c.name == "rho") c.required = true;
    }
    s.constants.push_back({"L0", "m", true, "start of the fin (distance from the clamp)"});
    s.constants.push_back({"L1", "m", true, "fin tip (distance from the clamp)"});
    s.constants.push_back({"b0", "m", true, "fin width at L0"});
    s.constants.push_back({"b1", "m", true, "fin width at L1"});
    // 000 Table IV, tail 1, with an assumed Γ2 = 1.0 + 0.1i.
    s.example.parameters = ipmc_detail::table3_parameters();
    s.example.parameters.insert(s.example.parameters.end(), {1.0, 0.1});
    s.example.constants = ipmc_detail::table_constants();
    s.example.constants.insert({{"L0", 0.018}, {"L1", 0.058}, {"b0", 0.020}, {"b1", 0.040}, {"rho", 1000.0}});
    s.example.input_min = 0.05;
    s.example.input_max = 10.0;
    s.example.points = 30;
    return s;
  }

  static IpmcFin observation(const Observations& data, std::size_t i) {
    IpmcFin row{data.variable("f")[i], static_cast<int>(data.variable("component")[i]), data.variable("H")[i],
                ipmc_detail::BeamConstants::from(data),
                {data.constant("L0"), data.constant("L1"), data.constant("b0"), data.constant("b1")},
                data.constant("rho")};
    if (!(row.fin.L1_m > row.fin.L0_m) || !(row.fin.L0_m < row.beam.geometry.L_m)) {
      throw InputError("constants", "fin geometry: need L0 < L (the fin is glued on the beam) and L1 > L0 (got L0 = " +
                                        std::to_string(row.fin.L0_m) + " m, L = " + std::to_string(row.beam.geometry.L_m) +
                                        " m, L1 = " + std::to_string(row.fin.L1_m) + " m)");
    }
    return row;
  }

  static std::vector<double> initial_guess(const Observations& data) {
    return Ipmc::scaled_coupling_guess<IpmcFin>(data);
  }

  static std::vector<DerivedValue> derived(const std::vector<double>& p, const Observations& data) {
    const IpmcFin row = observation_for_derived(data);
    const auto magnitude = [&](double f) { return abs(row.response(p.data(), f).w_per_V); };
    const double dc = magnitude(1e-4);
    return {{"H3_static", dc, "m/V", "static fin-tip displacement per volt (|H3| at 1e-4 Hz)"},
            {"f_cutoff", ipmc_detail::cutoff_frequency_hz(magnitude, dc, 1e-3, 1e3), "Hz",
             "-3 dB cutoff frequency of |H3|"}};
  }

 private:
  static IpmcFin observation_for_derived(const Observations& data) {
    return IpmcFin{0.0, bode::kMagnitude, 1.0, ipmc_detail::BeamConstants::from(data),
                   {data.constant("L0"), data.constant("L1"), data.constant("b0"), data.constant("b1")},
                   data.constant("rho")};
  }
};

}  // namespace fitbench::models
