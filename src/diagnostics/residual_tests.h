#pragma once
// What the residual tests share (residuals.h is the public contract, and says what each test does):
// the outcome of one test, the formatting of its detail and the small statistics they use, and the
// tests themselves, one file per family:
//   residual_support.cc  formatting, outcomes, the chi-square and normal distributions, centring
//   serial_tests.cc      runs, autocorrelation, Ljung–Box, Durbin–Watson (the residuals in input order)
//   noise_tests.cc       normality, heteroscedasticity (the noise model: the weights)
//   spectral_test.cc     the spectral peak (Fisher's g on the periodogram, or Lomb–Scargle)
//   residuals.cc         diagnose(): the rows in input order, every test, the verdict; JSON and report
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "fitbench/diagnostics/residuals.h"

namespace fitbench::diagnostics::detail {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kMinRowsCorrelation = 8;  // Ljung–Box, Durbin–Watson, spectral peak
constexpr std::size_t kMinRunsNonzero = 10;
constexpr std::size_t kMinRowsNormality = 20;
constexpr std::size_t kMinRowsBreuschPagan = 10;
constexpr double kUniformTolerance = 1e-6;  // relative spread of the time steps of "uniform" sampling
constexpr std::size_t kOversampling = 4;     // Lomb–Scargle grid steps per Fourier spacing

// ------------------------------------------------------------------------------------- formatting

std::string format(const char* spec, double value);

std::string p_text(double p);

// A frequency with three significant digits in fixed notation: 7.00, 54.1, 0.0500.
std::string hz_text(double f);

TestResult not_applicable(const std::string& name, const std::string& why);

TestResult computed(const std::string& name, double statistic, double p, const std::string& detail);

// A test with what it means when it rejects: a suffix for its detail, a phrase for the verdict or
// the noise remarks.
struct Outcome {
  TestResult result;
  std::string meaning;  // e.g. "too few, residuals cluster"
  std::string phrase;   // e.g. "systematic misfit against the input (runs p = 3e-05, ...)"
};

Outcome skip(const std::string& name, const std::string& why);

Outcome too_few(const std::string& name, std::size_t minimum, std::size_t n, const std::string& what = "rows");

// ------------------------------------------------------------------------------------- statistics

double chi_square_sf(double x, double dof);

double normal_cdf(double z);

// True when v is constant to rounding (its spread is within a few ulps of its size).
bool constant_to_rounding(const std::vector<double>& v);

std::vector<double> centered(const std::vector<double>& v);

double sum_of_squares(const std::vector<double>& v);

// ------------------------------------------------------------------------------------------ tests

Outcome runs_test(const std::vector<double>& r);

// ρ_0..ρ_lags of r about its mean (ss = Σ (r_i − mean)² > 0).
std::vector<double> autocorrelations(const std::vector<double>& r, double mean, double ss, std::size_t lags);

Outcome ljung_box_test(const std::vector<double>& rho, std::size_t n, std::size_t h);

Outcome durbin_watson_test(const std::vector<double>& r);

Outcome normality_test(const std::vector<double>& r, double mean);

// Koenker's studentised Breusch–Pagan test of r² against z; `against` names z ("input", "fitted value").
Outcome breusch_pagan_test(const std::string& name, const std::vector<double>& r, const std::vector<double>& z,
                           const std::string& against);

// Uniform sampling (every step within kUniformTolerance of the mean step): Fisher's g on the
// periodogram; else Lomb–Scargle on at most max_points rows. Sets the peak's frequency and its share
// of the variance.
Outcome spectral_test(const std::vector<double>& t, const std::vector<double>& r, double mean, double ss,
                      bool constant_residual, std::size_t max_points, double* frequency_hz, double* fraction);

}  // namespace fitbench::diagnostics::detail
