#pragma once
// Residual diagnostics: is what a fit leaves behind noise, or structure the model missed?
//
// diagnose() runs seven tests on the residual r_i = prediction − observation of n rows. Rows are
// first ordered by the model's input (a stable sort: ties keep their order), so the order-dependent
// tests (runs, autocorrelation, Ljung–Box, Durbin–Watson, spectrum) see structure *against the
// input*. Every vector must hold finite numbers only; a NaN or an infinity is a programmer error
// (assert). Nothing here throws.
//
// STRUCTURE tests decide `white`: runs, Ljung–Box and, for a time series, the spectral peak. Each
// applicable one is judged at alpha / k, k = the number of applicable structure tests (Bonferroni),
// so that on pure noise `white` is false at most about alpha of the time (the family level). The
// other four tests only inform: Durbin–Watson duplicates Ljung–Box at lag 1, and normality and
// heteroscedasticity are about the noise model (the weights), not about a missed signal; each is
// judged at alpha on its own and goes into `noise_remarks`, never into `white`.
// Every test reports the level it was judged at (`level`); rejects = p_value < level.
//
// The tests (ē = mean residual; "n" counts rows unless said otherwise):
//
//   runs (structure)  Wald–Wolfowitz runs test on the signs of r about zero, zeros dropped.
//     n₊, n₋ = positive / negative residuals, N = n₊ + n₋, R = number of runs (maximal blocks of one
//     sign) in input order. Under the null (signs exchangeable given n₊, n₋):
//       E R = 1 + 2 n₊ n₋ / N,   Var R = 2 n₊ n₋ (2 n₊ n₋ − N) / (N² (N − 1)).
//     statistic z = (R − E R)/√Var R (no continuity correction), two-sided p = erfc(|z|/√2).
//     Too few runs (z < 0): residuals cluster in blocks of one sign, a systematic misfit against the
//     input (missing curvature, a wrong shape). Too many (z > 0): signs alternate, as from
//     over-fitting or an oscillation near the sampling rate.
//     All N residuals of one sign: the conditional null is degenerate (Var R = 0), but a residual
//     that never crosses zero is the strongest clustering there is (the model is offset), so the
//     test stays applicable and falls back to the sign test: statistic = R = 1 (not a z-score) and
//     p = 2^(1−N), the chance that N independent residuals symmetric about zero all share one sign;
//     the detail says "all N nonzero residuals positive (negative)".
//     Not applicable with fewer than 10 nonzero residuals.
//
//   ljung_box (structure)  Q = n (n + 2) Σ_{k=1..h} ρ_k² / (n − k), with the autocorrelations
//     ρ_k = Σ_{i≥k} (r_i − ē)(r_{i−k} − ē) / Σ_i (r_i − ē)² in input order, h = options.max_lag
//     (0: min(10, n/5), at least 1; never more than n − 1). Null: chi-square with h degrees of
//     freedom, p = P(χ²_h > Q) (upper regularised incomplete gamma, Boost.Math). No degrees of
//     freedom are subtracted for fitted parameters (those of an ARMA model would be; a regression's
//     are not). Detects correlated residuals at any of lags 1..h: slow structure the model
//     missed, or coloured noise. Not applicable for n < 8 or a constant residual.
//
//   durbin_watson (informative)  d = Σ_{i≥1} (r_i − r_{i−1})² / Σ r_i² (raw residuals, mean not
//     removed), d ≈ 2 (1 − ρ₁). p-value for POSITIVE first-order autocorrelation (small d) from a
//     normal APPROXIMATION, with the exact null moments of d for independent N(0, σ²) residuals and
//     no regressors: E d = 2 (n − 1)/n, Var d = 4 (n² − 2) / (n² (n + 2)); p = Φ((d − E d)/√Var d).
//     The exact Durbin–Watson bounds depend on the design matrix, which is not known here. Not
//     applicable for n < 8 or an all-zero residual.
//
//   normality (informative)  D'Agostino–Pearson K² = Z_s² + Z_k², where Z_s is D'Agostino's (1970)
//     normalising transform of the sample skewness √b₁ = m₃/m₂^{3/2} and Z_k the Anscombe–Glynn
//     (1983) transform of the sample kurtosis b₂ = m₄/m₂² (m_j = central moments with divisor n);
//     the same formulas as scipy.stats.normaltest (except that a skewness of exactly 0 gives Z_s = 0,
//     where SciPy substitutes 1 for the transformed value). Null: chi-square with 2 degrees of freedom,
//     p = exp(−K²/2). Detects skewed, heavy-tailed or light-tailed noise: least squares is then
//     not maximum likelihood, and intervals that assume normality are off. Not applicable for
//     n < 20 (the kurtosis transform is not accurate below) or a constant residual.
//
//   heteroscedasticity_input, heteroscedasticity_fitted (informative)  Koenker's (1981) studentised
//     Breusch–Pagan test: LM = n R², R² of the least-squares regression of r_i² on [1, z_i], with
//     z = the input, or z = the fitted value. Null (constant variance): chi-square with 1 degree of
//     freedom. The sign of the slope says whether the spread grows or shrinks with z: the output's
//     sigma should then depend on z (weights). Not applicable for n < 10, a constant z (detail:
//     "constant input" / "constant fitted value": there is nothing to regress on), or a constant r².
//
//   spectral_peak (structure, time series only; otherwise not applicable, detail "not a time
//     series")  Periodogram of the mean-removed residual x against time (the input, in seconds).
//     Uniform sampling (every step within 1e-6 relative of (t_max − t_min)/(n − 1)): the DFT of all
//     n rows (for even n via a complex transform of half the length; see Cost below), periodogram
//     I_k = |X_k|²/n at the Fourier frequencies f_k = k/(n Δt), k = 1..m, m = ⌊(n − 1)/2⌋ (zero and
//     Nyquist excluded). Fisher's (1929) g = max I_k / Σ I_k, exact null for Gaussian white noise:
//       P(g > x) = Σ_{j=1..⌊1/x⌋} (−1)^{j−1} C(m, j) (1 − j x)^{m−1},
//     summed in extended precision until the terms vanish (the series alternates and its terms
//     decrease once they start to: the partial sums bracket p, Bonferroni's inequalities); when the
//     terms grow beyond 1e9 (only for unremarkable peaks, p ≈ 1) the large-m form
//     1 − (1 − e^{−m x})^m is used instead. statistic = g.
//     Non-uniform sampling: the Lomb–Scargle periodogram normalised by the sample variance
//     (Horne & Baliunas 1986), z(f) = [ (Σ x c)²/Σ c² + (Σ x s)²/Σ s² ] / (2 s²), c, s = cos, sin of
//     2πf (t − τ) with Scargle's time offset τ, on at most options.max_points rows (evenly
//     subsampled by index when there are more), at the frequencies f_j = j/(4 n' Δt̄),
//     j = 4, 5, ..., 4m (n' = rows used, Δt̄ = their mean spacing, m = ⌊(n' − 1)/2⌋): the Fourier
//     frequencies of the uniform case, oversampled 4 times, so that a tone between two of them
//     keeps about 95% of its power or more (at the Fourier spacing it could lose 60%). False-alarm
//     probability of the highest peak z: p = 1 − (1 − e^{−z})^M, M = 4m − 3 frequencies tried,
//     which treats them as independent: an approximation, conservative for the oversampled grid
//     (about m of them are independent). statistic = z.
//     Either way: dominant_frequency_hz = the peak's frequency, refined between grid frequencies
//     (uniform: Jacobsen's three-bin estimator with Candan's correction; non-uniform: the highest of
//     41 Lomb–Scargle evaluations within ±1 grid step, then a parabola); dominant_power_fraction =
//     the share of the residual's sum of squares explained by the sinusoid at the grid peak
//     (2 I_k / Σ x² uniform, 2 z / (n' − 1) non-uniform). A peak at the lowest grid frequency (one
//     cycle per record) is reported as a slow drift, not an oscillation. Detects a periodic signal
//     left in the residual: an unmodelled vibration, mains pickup, a wrong frequency in the model.
//     Not applicable for n < 8, all rows at the same time, or a constant residual.
//     Cost: uniform O(n log n) (mixed-radix FFT for lengths whose prime factors are ≤ 31, else
//     Bluestein; n = 1e6 in about 0.3 s on 2 cores); non-uniform O(max_points²) (4000: ~0.1 s).
//
// `autocorrelation` holds ρ_0..ρ_L for plots, L = min(max(h, 20), n − 1) (ρ_0 = 1); empty when the
// residual is constant or n < 2. Cost O(n L).
//
// Degenerate inputs: with n < 8 no structure test applies; `structure_tests` is then 0, `white` is
// true and the verdict says "white: no structure test applies (...)": vacuously white, not
// evidence of whiteness. An all-zero residual (a perfect fit) leaves every test not applicable
// (no sign, no variance): white = true, verdict "white: the residual is exactly zero (...)",
// noise_remarks "none", no NaN outside the not-applicable statistics.
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/json_read.h"

namespace fitbench::diagnostics {

struct TestResult {
  std::string name;  // "runs", "ljung_box", "durbin_watson", "normality", "heteroscedasticity_input",
                     // "heteroscedasticity_fitted", "spectral_peak"
  bool applicable = false;  // false: too few rows, or the test does not apply (statistic and p are
                            // then NaN and `detail` says why)
  double statistic = std::numeric_limits<double>::quiet_NaN();
  double p_value = std::numeric_limits<double>::quiet_NaN();
  double level = std::numeric_limits<double>::quiet_NaN();  // the level it is judged at (see above)
  bool rejects = false;                                     // applicable and p_value < level
  std::string detail;  // one line, e.g. "9 runs, 15.2 expected (11 +, 17 -): too few, residuals cluster
                       // (systematic misfit)"; a rejecting test's detail ends with ": <what it means>"
};

struct DiagnosticsOptions {
  double alpha = 0.01;            // family level of the whiteness decision, in (0, 1)
  std::size_t max_lag = 0;        // Ljung–Box lags h; 0: min(10, n/5), at least 1
  std::size_t max_points = 4000;  // the spectral test on non-uniform sampling uses at most this many
                                  // rows (evenly subsampled), at least 8
};

struct ResidualDiagnostics {
  std::size_t n = 0;
  bool time_series = false;
  TestResult runs, ljung_box, durbin_watson, normality, heteroscedasticity_input, heteroscedasticity_fitted,
      spectral_peak;
  double dominant_frequency_hz = std::numeric_limits<double>::quiet_NaN();    // time series only
  double dominant_power_fraction = std::numeric_limits<double>::quiet_NaN();  // share of Σ x² at the peak
  std::vector<double> autocorrelation;  // ρ_0..ρ_L, residuals ordered by input (see above)
  std::size_t structure_tests = 0;      // applicable structure tests: the Bonferroni divisor k
  bool white = true;                    // no structure test rejects
  // One line: "white: <the structure tests' p-values and level>" or "structured: <each rejecting
  // test and what it means>", e.g. "structured: autocorrelated (Ljung-Box p = 3e-12, lag-1
  // autocorrelation 0.52), periodic at 54.1 Hz (p = 1e-20, 12% of the variance)".
  std::string verdict;
  // One line on the noise model: "variance grows with the input (Breusch-Pagan p = 2e-05)",
  // "variance shrinks with the fitted value (...)", "non-normal: heavy-tailed (...)", joined by
  // "; ", or "none". Only tests rejecting at alpha are named.
  std::string noise_remarks;

  // {"n", "time_series", "tests": {<name>: {"statistic", "p_value", "level", "rejects", "applicable",
  //  "detail"}, ...}, "structure_tests", "white", "verdict", "noise_remarks", "dominant_frequency_hz",
  //  "dominant_power_fraction", "autocorrelation"}; every NaN is null.
  nlohmann::json to_json() const;
  // Reads what to_json writes (core::FitResult::from_json calls it on a fit document's
  // `diagnostics`): every member above, each test of `tests` by its name; null numbers read as NaN.
  // Members it does not know are ignored. A missing or malformed member is an InputError naming the
  // document and the member's path (json_read.h); nothing else is checked (e.g. that `white` agrees
  // with the tests: the document says what its fit found).
  static ResidualDiagnostics from_json(const json_read::Field& diagnostics);
  // Plain text, one line per test (name, statistic, p, judgement, detail, aligned), then the verdict
  // and the noise remarks; every line ends with '\n'.
  std::string report() const;
};

// residual: prediction − observation per row; input: the model's (first) input per row (time in
// seconds for a time series); fitted: the prediction per row. All the same length, all finite.
// Rows are ordered by input (stable sort) before the order-dependent tests.
ResidualDiagnostics diagnose(const std::vector<double>& residual, const std::vector<double>& input,
                             const std::vector<double>& fitted, bool time_series,
                             const DiagnosticsOptions& options = {});

// Noise standard deviation from the residual alone, insensitive to smooth structure in it: the
// pseudo-residuals of Gasser, Sroka and Jennen-Steinmetz (1986). With rows ordered by input x and
// i = 1..n−2 (0-based, interior rows):
//   a_i = (x_{i+1} − x_i)/(x_{i+1} − x_{i−1}),  b_i = (x_i − x_{i−1})/(x_{i+1} − x_{i−1}),
//   ẽ_i = a_i r_{i−1} + b_i r_{i+1} − r_i   (the miss of the straight line through the neighbours),
//   c_i² = 1/(a_i² + b_i² + 1)              (so that Var(c_i ẽ_i) = σ² for white noise),
//   σ̂² = Σ c_i² ẽ_i² / (n − 2).
// A trend that is locally linear on the scale of the spacing cancels, and the weights handle uneven
// spacing; where three neighbours share one x, a_i = b_i = 1/2. Returns NaN for n < 3.
double difference_noise_sigma(const std::vector<double>& residual, const std::vector<double>& input);

}  // namespace fitbench::diagnostics
