#pragma once
// Forward models fed by a fitted parameter JSON (`fitbench predict`): the way identified
// parameters reach a simulator. A fit JSON of an IPMC tail model (`ipmc` or `ipmc_fin`, written by
// `fitbench fit -o`) is turned back into the model's frequency response, from which this header
// computes the Bode data of the tail tip, the fish's steady swimming speed and Lighthill's Froude
// efficiency. The physics of the tail is NOT copied here: the response is the model struct's own
// `response(p, f_hz)` (models/ipmc.h, models/ipmc_fin.h, physics in models/ipmc_physics.h), with the
// struct built from the JSON's constants by the model's own `observation()`, as its derived() does.
//
// References: "000" = Chen, Shatara, Tan, IEEE/ASME Trans. Mechatronics 2010 (shared/seeds/000_*.txt),
// "001" = the 2012 Sci China Tech Sci thrust-efficiency paper (shared/seeds/001_*.txt, OCR),
// Lighthill, J. Fluid Mech. 44 (1970) 265–301 (000's ref. [37]); shared/notes/models.md §5.
//
// ---- What is read from a fit JSON (README "Forward models: fitbench predict") -------------------
// The file is read by core::read_fit_json (core/fit.h: a whole fit document, every member of its
// kind, else an InputError naming the file and the member); the tail model then takes from the
// typed core::FitResult:
//   model                     "ipmc" or "ipmc_fin"; anything else is an InputError naming the file
//                             and the field `model` and listing the supported models
//   status                    must be "converged" unless allow_unconverged (InputError naming `status`)
//   parameters.<name>.value   every parameter of the model spec, looked up by name and put in the
//                             spec's order (ipmc: kappa_e, alpha0, r2, d, r1, R_p, omega1, zeta1;
//                             ipmc_fin: the same, then Gamma2_re, Gamma2_im); a finite number, SI;
//                             a parameter the spec does not have is refused
//   parameters.<name>.unit    the spec's SI unit
//   constants.<name>.value    every constant the spec marks required (ipmc: L, W, h, T, C_minus;
//                             ipmc_fin: also rho, L0, L1, b0, b1), and the optional ones present
//                             (mu_v, or mu_m with rho and eta; see ipmc.h); a finite number, SI;
//                             a constant the spec does not have is refused
//   constants.<name>.unit     the spec's SI unit
//   covariance.not_identifiable  read only to warn (the prediction uses the point values)
//   covariance.parameters, covariance.covariance  when covariance.available: model parameters, a
//                             matrix of finite numbers with a non-negative diagonal (for --sigma)
// Every missing or malformed field is an InputError whose `where` is "<file>: <field>", e.g.
// "fit.json: constants.L0"; the models' own checks (fin geometry, a source for μ_v) are rethrown
// with the file name. A body-drag fit JSON (model `drag`) is read for parameters.C_D.value,
// constants.S.value [m²] and constants.rho.value [kg/m³] (units 1, m^2, kg/m^3), with the same
// status rule.
//
// ---- Bode data of the tip (000 eqs. 31, 32, 48) ---------------------------------------------------
//   ipmc:      H = H1(L, jω) [m/V],  H_d = H1d(L, jω) [rad/V]   (IPMC tip)
//   ipmc_fin:  H = H3(L1, jω) [m/V], H_d = H3d(L1, jω) [rad/V]  (fin tip)
// Columns: f [Hz], |H| [m/V], 20 lg(|H| / (1 m/V)) [dB], ∠H [deg], |H_d| [rad/V], ∠H_d [deg]. The
// phases are unwrapped along the (strictly increasing) frequency list: the first is arg ∈ (−180°,
// 180°], each next one the previous plus the wrapped difference of the raw args, in (−180°, 180°].
// This is the true continuous phase only if it changes by less than 180° between neighbours: give
// a grid fine enough for that (the IPMC phase changes by about 180° per decade near ω1).
//
// ---- Drive --------------------------------------------------------------------------------------
// V(t) = A sin ωt (sine), or the square wave of amplitude A (±A), whose Fourier series is
//   V(t) = (4A/π) Σ_{n = 1, 3, 5, …} sin(nωt)/n:
// harmonic n has the amplitude a_n = 4A/(πn). The tip then moves, by linearity, as
//   w(t)   = Σ_n a_n |H(jnω)|   sin(nωt + ∠H(jnω))     (000 eq. 49 per harmonic)
//   w_x(t) = Σ_n a_n |H_d(jnω)| sin(nωt + ∠H_d(jnω))   (000 eq. 50)
// The square wave is truncated to its first N odd harmonics (000 §IV-C takes N = 3).
//
// ---- Time averages at the tip ---------------------------------------------------------------------
// For the phasors ẇ_n = j nω a_n H(jnω), (w_x)_n = a_n H_d(jnω) (sin convention), products of
// different harmonics average to zero over a period, so
//   <ẇ²>     = Σ_n ½ |ẇ_n|²                 = Σ_n ½ a_n² n²ω² |H_n|²                   [m²/s²]
//   <w_x²>   = Σ_n ½ |(w_x)_n|²             = Σ_n ½ a_n² |H_d,n|²                      [1]
//   <ẇ w_x>  = Σ_n ½ Re(ẇ_n conj((w_x)_n)) = Σ_n ½ a_n² nω |H_n||H_d,n| sin(∠H_d,n − ∠H_n)  [m/s]
// (for one harmonic: <cos(ωt + φ) sin(ωt + ψ)> = ½ sin(ψ − φ)).
//
// ---- Lighthill's elongated-body theory at the tail tip (000 eqs. 1–4; 001 eq. 2) ------------------
// z runs from the body to the tip, the water streams past the fish at U in +z; W = ẇ + U w_x is the
// lateral velocity of the water the tip leaves behind. With the virtual mass per length at the tip
//   m = π S_c² ρ β / 4   [kg/m]   (000 eq. 2; S_c the tail width at the end: W for ipmc, b1 for
//                                  ipmc_fin; ρ the fluid density; β ≈ 1)
// the mean thrust, the mean work rate of the tail on the water and the energy left in the wake are
//   T = m (<ẇ W> − ½ <W²>) = (m/2)(<ẇ²> − U² <w_x²>)              [N]   (000 eq. 1)
//   P = m U <ẇ W>          = m U (<ẇ²> + U <ẇ w_x>)                [W]
//   E = ½ m U <W²>,  P = T U + E
// and the Froude efficiency is η = T U / P = 1 − E/P (001 eq. 2). P is the hydrodynamic power the
// tail delivers to the water, not the electrical power the IPMC draws.
// Check, a travelling wave w = a sin(ωt − kz) of phase speed V = ω/k: η = (1 + U/V)/2, Lighthill's
// result (tests/sim/forward_test.cc).
//
// Self-propelled speed: the mean thrust balances the body drag F_D = ½ C_D ρ S U² (000 eq. 3):
//   U = √( m <ẇ²> / (C_D ρ S + m <w_x²>) )                          (000 eq. 4, whose printed form
//                                                                    lacks the square root)
//   sine drive:   U = √( m A² ω² |H|² / (2 C_D ρ S + m A² |H_d|²) )   (000 eq. 51)
//   square wave:  U = √( m (8A²ω²/π²) Σ_n |H(jnω)|² / (C_D ρ S + m (8A²/π²) Σ_n |H_d(jnω)|²/n²) )
//                                                                    (000 eq. 52, n odd)
// (a_n² n² = 16A²/π² for every n: the square wave's velocity harmonics do not fall off; keeping only
// n = 1, eq. 52 is eq. 51 with the amplitude 4A/π — a test.)
//
// Efficiency at the self-propelled speed, one harmonic (sine drive), with Δ = ∠H_d − ∠H:
//   η = (ω²|H|² − U²|H_d|²) / (2 (ω²|H|² + U ω |H| |H_d| sin Δ))
// (for the square wave the sums over n above). 001's eq. 16, as printed (OCR), has the denominator
// 2(ω²|R3|² + U ω |R3| |R3d|): the same expression with sin Δ replaced by 1, i.e. it treats ẇ and
// w_x as if they were in phase. They are not: ẇ leads w by 90°, so <ẇ w_x> carries sin Δ. We
// implement the sin Δ form, which follows from the time averages above (and reproduces Lighthill's
// travelling-wave result, which the printed form does not).
// For both tail models Δ = 0 exactly: one bending mode moves the whole tail in phase.
//   ipmc:      H1d/H1 = φ1'(L)/φ1(L) (real, > 0)
//   ipmc_fin:  H3d/H3 = φ1'(L0)/(φ1(L0) + D φ1'(L0)) (real, > 0): in the 2×2 solve of ipmc_physics.h,
//              (1 + F_s) A − B_s E = φ q0 and (1 + C_s) E − A J_s = φ' q0 with A = φ q0, E = φ' q0,
//              so H2 = φ q0/det and H2d = φ' q0/det share the phase of q0/det.
// So the cross term vanishes, P = m U <ẇ²>, and 001's printed form, which keeps a positive cross
// term, UNDERestimates η (000's tail 1 at 0.75 Hz, near its resonance, sine drive: 0.445 here, 0.335 by the
// printed form).
// Bounds that follow: at the self-propelled speed T = F_D > 0, P > 0 (|<ẇ w_x>| ≤ √(<ẇ²><w_x²>)
// and U²<w_x²> < <ẇ²>), so 0 < η ≤ 1. When <ẇ w_x> ≥ 0 (H_d in phase with H, or leading it by less
// than 180°), η ≤ ½; in phase (<ẇ w_x> = 0, both models here), η = ½ C_D ρ S / (C_D ρ S + m <w_x²>)
// exactly, which tends to ½ — not to 0 — as the drive amplitude, and with it U, tends to 0 (sine
// drive: η = C_D ρ S / (2 C_D ρ S + m A² |H_d|²)). η > ½ needs a wave travelling to the tip (slope
// lagging the displacement), which a single bending mode does not make.
//
// ---- Uncertainty of a prediction (--sigma) -------------------------------------------------------
// Every column c of predict_table is a function y_c(p) of the fit's parameters. Its standard deviation
// is carried from the fit's covariance C of the free parameters (covariance.parameters and
// covariance.covariance of the fit JSON) by linearisation:
//   σ_c(f) = √( J_c(f) C J_c(f)ᵀ ),   J_c,j(f) = ∂y_c(f)/∂p_j   by central differences of step
//   h_j = 1e-3 √C_jj (phase differences wrapped into (−180°, 180°] before dividing).
// What this leaves out: the parameters the fit held fixed (d, r1, R_p, ω1, ζ1 by default) and the
// constants, the drive and the drag count as exact; and the linearisation holds while y_c changes
// little across ±σ of the parameters — near a sharp resonance a large σ_c means "not predictable from
// this fit", not a Gaussian band. A fit without a covariance (covariance.available false) has no
// σ: InputError naming covariance.available, with the fit's own message.
//
// ---- Failure behaviour --------------------------------------------------------------------------
// Bad files, fields, options and frequency lists throw fitbench::InputError (the CLI: exit code 2,
// nothing written). A response that is not finite at a requested frequency is an InputError naming
// the frequency. Frequencies must be finite and > 0 and strictly increasing.
#include <complex>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

namespace fitbench::core {
struct FitResult;
}

namespace fitbench::sim::forward {

// The tail models a fit JSON may name.
std::vector<std::string> supported_models();  // {"ipmc", "ipmc_fin"}

// Displacement and slope per volt at the tip: H [m/V], H_d [rad/V].
struct TipPhasors {
  std::complex<double> H;
  std::complex<double> H_d;
};

// The tail's response rebuilt from a fit JSON (see the header comment for the fields read).
class TailModel {
 public:
  // From the fit read from `source` (a file name, used in messages). Throws InputError.
  static TailModel from_fit(const core::FitResult& fit, const std::string& source, bool allow_unconverged);
  // from_fit(core::FitResult::from_json(fit, source), ...): `fit` is the parsed JSON of `source`.
  static TailModel from_json(const nlohmann::json& fit, const std::string& source, bool allow_unconverged);
  // from_fit(core::read_fit_json(path), path, ...). Throws InputError (unreadable, not JSON, ...).
  static TailModel read(const std::string& path, bool allow_unconverged);

  const std::string& model() const { return model_; }
  const std::string& source() const { return source_; }
  // SI, in the model spec's parameter order.
  const std::vector<double>& parameters() const { return parameters_; }
  const std::map<std::string, double>& constants() const { return constants_; }
  // S_c, the tail width at the end [m]: W (ipmc) or b1 (ipmc_fin).
  double tail_width_m() const;
  // constants.rho of the fit when present (required by ipmc_fin) [kg/m³].
  std::optional<double> fluid_density() const;
  // Names in covariance.not_identifiable (empty when none or absent).
  const std::vector<std::string>& not_identifiable() const { return not_identifiable_; }
  // covariance.parameters (the free parameters, in the matrix's order) and covariance.covariance (SI),
  // when the fit had one (covariance.available true); else empty names and why in covariance_message().
  const std::vector<std::string>& free_names() const { return free_names_; }
  const Eigen::MatrixXd& covariance() const { return covariance_; }
  const std::string& covariance_message() const { return covariance_message_; }
  // A copy with parameter `name` (a model parameter) set to `value` [SI]; the covariance is kept.
  TailModel with_parameter(const std::string& name, double value) const;

  // H and H_d at f_hz > 0 by the model's own response(p, f). Throws InputError if not finite.
  TipPhasors response(double f_hz) const;

  TailModel(const TailModel&);
  TailModel& operator=(const TailModel&);
  TailModel(TailModel&&) noexcept;
  TailModel& operator=(TailModel&&) noexcept;
  ~TailModel();

 private:
  TailModel();
  struct Impl;
  std::string model_, source_;
  std::vector<double> parameters_;
  std::map<std::string, double> constants_;
  std::vector<std::string> not_identifiable_;
  std::vector<std::string> free_names_;
  Eigen::MatrixXd covariance_;
  std::string covariance_message_;
  std::unique_ptr<Impl> impl_;
};

// Body drag F_D = ½ C_D ρ S U² (000 eq. 3).
struct BodyDrag {
  double C_D = 0.0;       // [1]
  double S_m2 = 0.0;      // wetted area [m²]
  double rho_kg_m3 = 0.0; // fluid density [kg/m³]
  double force_N(double U_m_s) const { return 0.5 * C_D * rho_kg_m3 * S_m2 * U_m_s * U_m_s; }
  // From a fit of model `drag`: parameters.C_D.value, constants.S.value, constants.rho.value.
  static BodyDrag from_fit(const core::FitResult& fit, const std::string& source, bool allow_unconverged);
  // As TailModel's: the parsed JSON, or the file.
  static BodyDrag from_json(const nlohmann::json& fit, const std::string& source, bool allow_unconverged);
  static BodyDrag read(const std::string& path, bool allow_unconverged);
};

enum class Wave { kSine, kSquare };

// The drive: amplitude A [V] (a sine A sin ωt, or a square wave ±A), and for the square wave the
// number of odd harmonics kept (n = 1, 3, …, 2N − 1).
struct Drive {
  Wave wave = Wave::kSine;
  double amplitude_V = 3.3;
  int harmonics = 3;
};

// One sine component of the drive: V_n(t) = amplitude_V sin(n ω t).
struct Harmonic {
  int n;
  double amplitude_V;
};
// sine: {(1, A)}; square: {(n, 4A/(πn)) for n = 1, 3, …, 2N − 1}. Throws InputError for A ≤ 0 or N < 1.
std::vector<Harmonic> drive_harmonics(const Drive& drive);

// The tip's response to one harmonic: its order n, voltage amplitude a_n [V], and H, H_d at n ω.
struct TipHarmonic {
  int n;
  double amplitude_V;
  TipPhasors phasors;
};
std::vector<TipHarmonic> tip_harmonics(const TailModel& tail, const Drive& drive, double f_hz);

// <ẇ²> [m²/s²], <w_x²> [1], <ẇ w_x> [m/s] at the tip (header comment), ω = 2π f_hz the fundamental.
struct TipAverages {
  double wdot2 = 0.0;
  double wx2 = 0.0;
  double wdot_wx = 0.0;
};
TipAverages tip_averages(const std::vector<TipHarmonic>& harmonics, double f_hz);

// m = π S_c² ρ β / 4 [kg/m] (000 eq. 2).
double virtual_mass_per_length(double tail_width_m, double rho_kg_m3, double beta);

// Lighthill's mean thrust, power, efficiency at a given speed U ≥ 0 (header comment).
struct Swimming {
  double U_m_s = 0.0;
  double thrust_N = 0.0;     // T = (m/2)(<ẇ²> − U²<w_x²>)
  double power_W = 0.0;      // P = m U (<ẇ²> + U <ẇ w_x>)
  double efficiency = 0.0;   // η = T U / P (0 when P = 0, i.e. U = 0)
};
Swimming swimming_at_speed(const TipAverages& a, double m_kg_m, double U_m_s);

// U = √(m <ẇ²> / (C_D ρ S + m <w_x²>)) [m/s] (000 eq. 4), and the swimming state there.
double self_propelled_speed(const TipAverages& a, double m_kg_m, const BodyDrag& drag);
Swimming self_propelled(const TipAverages& a, double m_kg_m, const BodyDrag& drag);

// 000's closed forms, transcribed as printed, for the tests: eq. 51 (sine drive of amplitude A) and
// eq. 52 (square wave; H_mag[k], Hd_mag[k] are |H|, |H_d| at the k-th odd harmonic (2k + 1) ω).
double speed_eq51(double m_kg_m, double A_V, double omega_rad_s, double H_mag, double Hd_mag, const BodyDrag& drag);
double speed_eq52(double m_kg_m, double A_V, double omega_rad_s, const std::vector<double>& H_mag,
                  const std::vector<double>& Hd_mag, const BodyDrag& drag);

// Phases [rad] unwrapped along the list: out[0] = raw[0] wrapped into (−π, π], out[k] = out[k−1] +
// wrap(raw[k] − raw[k−1]) with wrap into (−π, π].
std::vector<double> unwrap_phase(const std::vector<double>& raw_rad);

// ---- Tables and CSV -----------------------------------------------------------------------------

enum class Quantity { kBode, kSpeed, kEfficiency };

struct PredictOptions {
  Quantity quantity = Quantity::kBode;
  Drive drive;
  double beta = 1.0;
  std::optional<BodyDrag> drag;  // required for speed and efficiency
  bool with_sigma = false;       // predict_csv: a standard-deviation column after each quantity
};

// Frequencies [Hz]: n points from lo to hi (both included), linear or logarithmic. Throws
// InputError("--range", ...) unless 0 < lo < hi finite and n ≥ 2.
std::vector<double> frequency_range(double lo_hz, double hi_hz, int n, bool logarithmic);
// Throws InputError(where, ...) unless every f is finite, > 0 and the list strictly increasing.
void check_frequencies(const std::vector<double>& f_hz, const std::string& where);

// The CSV header line (no newline) of a quantity (with_sigma: each column but f_Hz followed by its
// standard deviation, named <column>_sigma, e.g. "f_Hz,U_m_per_s,U_m_per_s_sigma"):
//   bode:        f_Hz,mag_m_per_V,mag_dB_re_1m_per_V,phase_deg,slope_mag_rad_per_V,slope_phase_deg
//   speed:       f_Hz,U_m_per_s
//   efficiency:  f_Hz,U_m_per_s,thrust_N,power_W,efficiency_1
std::string csv_header(Quantity q, bool with_sigma = false);

// The rows (one per frequency, the header's columns in SI/the header's units) and the CSV text
// (header, then one line per frequency, numbers as %.12g, "\n" line ends). Throws InputError when
// the drag is missing for speed/efficiency or ρ is inconsistent (see predict_csv).
std::vector<std::vector<double>> predict_table(const TailModel& tail, const std::vector<double>& f_hz,
                                               const PredictOptions& options);
// ∂(column c of predict_table)/∂(free parameter j) at every frequency (the header comment's central
// differences): columns[c] is rows × free, columns[0] (f_Hz) zero. Throws InputError when the fit has
// no covariance.
struct PredictionJacobian {
  std::vector<std::string> free_names;
  Eigen::MatrixXd covariance;           // of the free parameters, SI
  std::vector<Eigen::MatrixXd> columns;
};
PredictionJacobian prediction_jacobian(const TailModel& tail, const std::vector<double>& f_hz,
                                       const PredictOptions& options);
// σ of every entry of predict_table (the same shape; f_Hz's σ is 0).
std::vector<std::vector<double>> predict_sigma(const TailModel& tail, const std::vector<double>& f_hz,
                                               const PredictOptions& options);
// For speed and efficiency the fluid density ρ is the drag's (used in F_D and in m); when the tail's
// fit also has constants.rho it must agree to 1e-9 relative (one fluid), else InputError.
std::string predict_csv(const TailModel& tail, const std::vector<double>& f_hz, const PredictOptions& options);

}  // namespace fitbench::sim::forward
