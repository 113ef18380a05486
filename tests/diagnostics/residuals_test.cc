// Residual diagnostics (src/diagnostics/residuals.cc).
#include "fitbench/diagnostics/residuals.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include "../support/common.h"

namespace fitbench::diagnostics {
namespace {

using testing_support::kPi;

// Standard normal deviates: Box–Muller on std::mt19937_64 (no library distribution, so the same
// numbers on every platform).
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double radius = std::sqrt(-2.0 * std::log(1.0 - uniform()));
    const double angle = 2.0 * kPi * uniform();
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// splitmix64, mirrored in the Python that computed the reference values below.
std::uint64_t splitmix64(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::vector<double> uniform_times(std::size_t n, double dt) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = dt * static_cast<double>(i);
  return t;
}

// dt (i + U(−0.4, 0.4)): sorted, clearly non-uniform.
std::vector<double> jittered_times(std::size_t n, double dt, Gaussian& random) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = dt * (static_cast<double>(i) + 0.8 * (random.uniform() - 0.5));
  return t;
}

std::vector<double> white_noise(std::size_t n, double sigma, Gaussian& random) {
  std::vector<double> e(n);
  for (double& v : e) v = sigma * random.next();
  return e;
}

using testing_support::contains;

// Relative tolerance for the reference values.
void expect_relative(double actual, double expected, double tolerance = 1e-9) {
  EXPECT_NEAR(actual, expected, tolerance * std::abs(expected)) << "expected " << expected;
}

// ------------------------------------------------------------------------------ reference values
//
// Computed with /usr/bin/python3 (NumPy 1.24, SciPy 1.10, Debian 12), independently of this code:
//   runs: the formulas of the header in NumPy, p = 2 * scipy.stats.norm.sf(|z|);
//   ljung_box: NumPy autocorrelations, Q by formula, p = scipy.stats.chi2.sf(Q, 6);
//   durbin_watson: the null moments from the traces of the n×n Durbin–Watson matrix A
//     (E d = tr A / n, Var d = 2 (n tr A² − (tr A)²) / (n² (n + 2))), p = scipy.stats.norm.cdf;
//   normality: scipy.stats.normaltest;
//   heteroscedasticity: n R² of numpy.linalg.lstsq of e² on [1, z], p = scipy.stats.chi2.sf(·, 1);
//   spectral (uniform): numpy.fft.fft, Fisher's exact series summed in fractions.Fraction (exact
//     rational arithmetic from the float g);
//   spectral (jittered): scipy.signal.lombscargle(t − t₀, e − ē, ω_j) / numpy.var(e − ē, ddof=1),
//     ω_j = 2π (j/4) n / ((t_max − t₀)(n − 1)), j = 4..56, p = −expm1(M log1p(−e^{−z})), M = 53;
//   difference_noise_sigma: the Gasser–Sroka–Jennen-Steinmetz formula of the header in NumPy.

const std::vector<double> kResidual = {0.52,  -0.31, 0.87,  1.12, -0.45, 0.08, -1.36, 0.64, 0.29,  -0.77,
                                       1.51,  -0.12, -0.93, 0.41, 0.36,  -0.58, 2.05, -0.24, 0.71, -1.08,
                                       0.15,  0.94,  -0.66, -0.19, 1.27, -0.83, 0.33, -1.45, 0.58, 0.02};

// t_i = 0.1 i + 0.1 ((37 i mod 11) − 5)/200, as in the Python.
std::vector<double> reference_jittered_times() {
  std::vector<double> t(kResidual.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    t[i] = 0.1 * static_cast<double>(i) + (static_cast<double>((i * 37) % 11) - 5.0) / 200.0 * 0.1;
  }
  return t;
}

std::vector<double> reference_fitted(const std::vector<double>& t) {
  std::vector<double> f(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) f[i] = 2.0 + 0.5 * t[i] + 0.1 * t[i] * t[i];
  return f;
}

TEST(DiagnosticsReference, EveryTestOnAFixedUniformTimeSeries) {
  const std::vector<double> t = uniform_times(kResidual.size(), 0.1);
  const ResidualDiagnostics d = diagnose(kResidual, t, reference_fitted(t), true);
  ASSERT_EQ(d.n, 30u);
  // 23 runs with 17 positive and 13 negative.
  expect_relative(d.runs.statistic, 2.751032682421522);
  expect_relative(d.runs.p_value, 0.005940771592530361);
  EXPECT_TRUE(contains(d.runs.detail, "23 runs")) << d.runs.detail;
  expect_relative(d.ljung_box.statistic, 7.732730011380192);
  expect_relative(d.ljung_box.p_value, 0.2583453890648253);
  expect_relative(d.durbin_watson.statistic, 2.797604634269004);
  expect_relative(d.durbin_watson.p_value, 0.992802433821302);
  expect_relative(d.normality.statistic, 0.21405293325078528);
  expect_relative(d.normality.p_value, 0.8985018923626108);
  expect_relative(d.heteroscedasticity_input.statistic, 0.06534499314500453);
  expect_relative(d.heteroscedasticity_input.p_value, 0.7982391246901337);
  expect_relative(d.heteroscedasticity_fitted.statistic, 0.031180729769240134);
  expect_relative(d.heteroscedasticity_fitted.p_value, 0.8598377858054128);
  // n = 30 is not a power of 2: the Bluestein path. Peak at k = 11 (3.67 Hz).
  expect_relative(d.spectral_peak.statistic, 0.2605512506410958);
  expect_relative(d.spectral_peak.p_value, 0.2703109117124262);
  expect_relative(d.dominant_power_fraction, 0.23688673345761194);
  EXPECT_NEAR(d.dominant_frequency_hz, 11.0 / 3.0, 0.5 / 3.0);  // refined within half a bin
  const std::vector<double> acf = {1.0,
                                   -0.4214228297336772,
                                   0.01775838840059021,
                                   0.06313009710203457,
                                   -0.20229735186561962,
                                   0.0703423667535918,
                                   0.00142577336317218,
                                   -0.05367840470376897,
                                   0.3601545782873361,
                                   -0.37465063269164733,
                                   0.05048041542914723,
                                   0.0052109789832402,
                                   -0.22598073809622654,
                                   0.17544088399458077,
                                   0.14310077402360188,
                                   -0.11435528853229883,
                                   0.10907109620007625,
                                   -0.15261737722611984,
                                   0.09119269828929842,
                                   0.00683808905611389,
                                   -0.13425497869642503};
  ASSERT_EQ(d.autocorrelation.size(), acf.size());
  for (std::size_t k = 0; k < acf.size(); ++k) EXPECT_NEAR(d.autocorrelation[k], acf[k], 1e-12) << "lag " << k;
  // Three structure tests at 0.01/3: the runs test (p = 0.0059) does not reject, so white.
  EXPECT_EQ(d.structure_tests, 3u);
  EXPECT_DOUBLE_EQ(d.runs.level, 0.01 / 3.0);
  EXPECT_DOUBLE_EQ(d.normality.level, 0.01);
  EXPECT_FALSE(d.runs.rejects);
  EXPECT_TRUE(d.white);
  EXPECT_TRUE(contains(d.verdict, "white: ")) << d.verdict;
  // At alpha = 0.05 (each structure test at 0.0167) the surplus of runs is structure.
  DiagnosticsOptions loose;
  loose.alpha = 0.05;
  const ResidualDiagnostics e = diagnose(kResidual, t, reference_fitted(t), true, loose);
  EXPECT_TRUE(e.runs.rejects);
  EXPECT_FALSE(e.white);
  EXPECT_TRUE(contains(e.verdict, "structured: alternating signs")) << e.verdict;
  EXPECT_TRUE(contains(e.runs.detail, "too many")) << e.runs.detail;
}

TEST(DiagnosticsReference, LombScargleOnJitteredTimes) {
  const std::vector<double> t = reference_jittered_times();
  const ResidualDiagnostics d = diagnose(kResidual, t, reference_fitted(t), true);
  ASSERT_TRUE(d.spectral_peak.applicable);
  EXPECT_TRUE(contains(d.spectral_peak.detail, "Lomb-Scargle")) << d.spectral_peak.detail;
  expect_relative(d.spectral_peak.statistic, 5.516102306321259);
  expect_relative(d.spectral_peak.p_value, 0.19230340794037756);
  expect_relative(d.dominant_power_fraction, 0.380420848711811);
  EXPECT_TRUE(contains(d.spectral_peak.detail, "53 frequencies")) << d.spectral_peak.detail;
}

TEST(DiagnosticsReference, FisherOnAPowerOfTwoLength) {
  std::vector<double> e = kResidual;
  e.push_back(0.47);
  e.push_back(-0.61);
  const std::vector<double> t = uniform_times(e.size(), 0.1);
  const ResidualDiagnostics d = diagnose(e, t, reference_fitted(t), true);
  expect_relative(d.spectral_peak.statistic, 0.33787080137070413);
  expect_relative(d.spectral_peak.p_value, 0.04668215194215047);
  expect_relative(d.dominant_power_fraction, 0.30143544770155917);
}

// splitmix64 noise, uniform on [−0.5, 0.5), plus A sin(2π 12.3 Hz t), at 100 Hz. The lengths take
// every path of the transform: 1000 (even: half length 500 = 2² 5³, mixed radix), 998 (half length
// 499, a prime: Bluestein), 999 (odd, 27 · 37: Bluestein on the full length), 75 (odd, 3 · 5²).
TEST(DiagnosticsReference, FisherExactSeriesAtLargerM) {
  struct Case {
    std::size_t n;
    double amplitude, g, p;
  };
  for (const Case c : {Case{1000, 0.02, 0.013622416313586393, 0.42483017095817965},
                       Case{1000, 0.07, 0.03475789321964666, 1.1141821769007709e-05},
                       Case{998, 0.07, 0.028426621127815785, 0.00029686827922783453},
                       Case{999, 0.07, 0.03344365756102654, 2.1939719019528797e-05},
                       Case{75, 0.07, 0.11997813682322168, 0.3381523559890111}}) {
    std::uint64_t state = 2026;
    std::vector<double> e(c.n);
    for (std::size_t i = 0; i < e.size(); ++i) {
      e[i] = static_cast<double>(splitmix64(&state) >> 11) * 0x1.0p-53 - 0.5 +
             c.amplitude * std::sin(2.0 * kPi * 12.3 * 0.01 * static_cast<double>(i));
    }
    const std::vector<double> t = uniform_times(e.size(), 0.01);
    const ResidualDiagnostics d = diagnose(e, t, t, true);
    SCOPED_TRACE("n = " + std::to_string(c.n));
    expect_relative(d.spectral_peak.statistic, c.g);
    expect_relative(d.spectral_peak.p_value, c.p, 1e-7);
  }
}

TEST(DiagnosticsReference, DifferenceNoiseSigmaOnJitteredTimes) {
  expect_relative(difference_noise_sigma(kResidual, reference_jittered_times()), 1.084439714583247);
}

// The order-dependent tests see the rows sorted by input, whatever order they come in.
TEST(DiagnosticsReference, RowsAreOrderedByInputFirst) {
  const std::vector<double> t = reference_jittered_times();
  const std::vector<double> fitted = reference_fitted(t);
  std::vector<std::size_t> permutation(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) permutation[i] = (i * 7) % t.size();  // 7 and 30 coprime
  std::vector<double> e2, t2, f2;
  for (std::size_t i : permutation) {
    e2.push_back(kResidual[i]);
    t2.push_back(t[i]);
    f2.push_back(fitted[i]);
  }
  const ResidualDiagnostics a = diagnose(kResidual, t, fitted, true);
  const ResidualDiagnostics b = diagnose(e2, t2, f2, true);
  expect_relative(b.runs.statistic, a.runs.statistic, 1e-12);
  expect_relative(b.ljung_box.statistic, a.ljung_box.statistic, 1e-12);
  expect_relative(b.durbin_watson.statistic, a.durbin_watson.statistic, 1e-12);
  expect_relative(b.spectral_peak.statistic, a.spectral_peak.statistic, 1e-9);
  expect_relative(b.heteroscedasticity_input.statistic, a.heteroscedasticity_input.statistic, 1e-9);
  expect_relative(difference_noise_sigma(e2, t2), difference_noise_sigma(kResidual, t), 1e-12);
}

// ------------------------------------------------------------------------------------------- size

// Rejection rates on Gaussian white noise, n = 200, 300 seeds.
void check_size(bool jittered) {
  constexpr int kSeeds = 300;
  const std::vector<std::string> names = {"runs", "ljung_box", "spectral_peak", "durbin_watson", "normality",
                                          "heteroscedasticity_input", "heteroscedasticity_fitted"};
  std::vector<int> below_05(names.size(), 0), below_01(names.size(), 0), rejects(names.size(), 0);
  int not_white = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    Gaussian random(1000 + static_cast<std::uint64_t>(seed));
    const std::vector<double> t = jittered ? jittered_times(200, 0.01, random) : uniform_times(200, 0.01);
    const std::vector<double> e = white_noise(200, 1.0, random);
    std::vector<double> fitted(200);
    for (std::size_t i = 0; i < 200; ++i) fitted[i] = 3.0 * t[i] + 0.5 * random.next();
    const ResidualDiagnostics d = diagnose(e, t, fitted, true);
    ASSERT_EQ(d.structure_tests, 3u);
    const TestResult* tests[] = {&d.runs,      &d.ljung_box,
                                 &d.spectral_peak, &d.durbin_watson,
                                 &d.normality, &d.heteroscedasticity_input,
                                 &d.heteroscedasticity_fitted};
    for (std::size_t j = 0; j < names.size(); ++j) {
      ASSERT_TRUE(tests[j]->applicable) << names[j];
      below_05[j] += tests[j]->p_value < 0.05;
      below_01[j] += tests[j]->p_value < 0.01;
      rejects[j] += tests[j]->rejects;
    }
    not_white += !d.white;
  }
  std::cout << (jittered ? "jittered" : "uniform") << " sampling, " << kSeeds << " white-noise residuals:\n";
  for (std::size_t j = 0; j < names.size(); ++j) {
    std::cout << "  " << names[j] << ": p < 0.05 " << below_05[j] << ", p < 0.01 " << below_01[j] << ", rejects "
              << rejects[j] << "\n";
    EXPECT_LE(below_05[j], 2.5 * 0.05 * kSeeds) << names[j];
    EXPECT_GE(below_05[j], 0.2 * 0.05 * kSeeds) << names[j];  // a p-value stuck at 1 would fail here
    EXPECT_LE(below_01[j], 2.5 * 0.01 * kSeeds) << names[j];
    const double level = j < 3 ? 0.01 / 3.0 : 0.01;
    EXPECT_LE(rejects[j], std::max(2.5 * level * kSeeds, 3.0)) << names[j];
  }
  std::cout << "  not white: " << not_white << "\n";
  EXPECT_LE(not_white, 0.02 * kSeeds);
}

TEST(DiagnosticsSize, WhiteNoiseUniformSampling) { check_size(false); }
TEST(DiagnosticsSize, WhiteNoiseJitteredSampling) { check_size(true); }

// ------------------------------------------------------------------------------------------ power

TEST(DiagnosticsPower, AutoregressiveResidualIsAutocorrelated) {
  int flagged = 0;
  for (int seed = 0; seed < 100; ++seed) {
    Gaussian random(5000 + static_cast<std::uint64_t>(seed));
    std::vector<double> e(200);
    double previous = random.next() / std::sqrt(1.0 - 0.25);  // stationary start
    for (double& v : e) v = previous = 0.5 * previous + random.next();
    const std::vector<double> t = uniform_times(200, 0.01);
    const ResidualDiagnostics d = diagnose(e, t, t, true);
    flagged += d.ljung_box.rejects && !d.white && contains(d.verdict, "autocorrelated");
  }
  std::cout << "AR(1), rho = 0.5, n = 200: flagged autocorrelated in " << flagged << " of 100\n";
  EXPECT_GE(flagged, 95);
}

// 0.5 sigma at 7 Hz, 100 Hz for 20 s, in unit noise.
int periodic_flagged(bool jittered, std::size_t max_points) {
  int flagged = 0;
  DiagnosticsOptions options;
  options.max_points = max_points;
  for (int seed = 0; seed < 100; ++seed) {
    Gaussian random(7000 + static_cast<std::uint64_t>(seed));
    const std::vector<double> t = jittered ? jittered_times(2000, 0.01, random) : uniform_times(2000, 0.01);
    std::vector<double> e = white_noise(2000, 1.0, random);
    for (std::size_t i = 0; i < e.size(); ++i) e[i] += 0.5 * std::sin(2.0 * kPi * 7.0 * t[i] + 0.3);
    const ResidualDiagnostics d = diagnose(e, t, t, true, options);
    flagged += d.spectral_peak.rejects && std::abs(d.dominant_frequency_hz - 7.0) < 0.05 &&
               contains(d.verdict, "periodic at ");
  }
  std::cout << (jittered ? "jittered" : "uniform") << " sampling, " << max_points
            << " points at most: 7 Hz flagged in " << flagged << " of 100\n";
  return flagged;
}

TEST(DiagnosticsPower, SinusoidIsPeriodicUniformSampling) { EXPECT_GE(periodic_flagged(false, 4000), 95); }
TEST(DiagnosticsPower, SinusoidIsPeriodicJitteredSampling) { EXPECT_GE(periodic_flagged(true, 4000), 95); }
TEST(DiagnosticsPower, SinusoidIsPeriodicJitteredAndSubsampled) { EXPECT_GE(periodic_flagged(true, 500), 95); }

// A noiseless tone halfway between two grid frequencies (7.025 Hz, grid step 0.05 Hz).
TEST(DiagnosticsPower, PeakFrequencyIsRefinedBetweenGridFrequencies) {
  Gaussian random(3);
  for (bool jittered : {false, true}) {
    const std::vector<double> t = jittered ? jittered_times(2000, 0.01, random) : uniform_times(2000, 0.01);
    std::vector<double> e(t.size());
    for (std::size_t i = 0; i < e.size(); ++i) e[i] = std::sin(2.0 * kPi * 7.025 * t[i]);
    const ResidualDiagnostics d = diagnose(e, t, t, true);
    EXPECT_NEAR(d.dominant_frequency_hz, 7.025, 0.002) << (jittered ? "jittered" : "uniform");
  }
}

TEST(DiagnosticsPower, VarianceGrowingWithTheInputIsHeteroscedastic) {
  int flagged = 0;
  for (int seed = 0; seed < 100; ++seed) {
    Gaussian random(9000 + static_cast<std::uint64_t>(seed));
    std::vector<double> x(200), e(200), fitted(200);
    for (std::size_t i = 0; i < 200; ++i) {
      x[i] = 10.0 * random.uniform();
      e[i] = std::sqrt(0.2 + x[i]) * random.next();  // variance linear in x
      fitted[i] = random.next();                      // unrelated to the spread
    }
    const ResidualDiagnostics d = diagnose(e, x, fitted, false);
    flagged += d.heteroscedasticity_input.rejects && contains(d.noise_remarks, "variance grows with the input");
  }
  std::cout << "variance linear in the input, n = 200: flagged in " << flagged << " of 100\n";
  EXPECT_GE(flagged, 95);
}

TEST(DiagnosticsPower, QuadraticTrendFailsTheRunsTest) {
  int flagged = 0;
  for (int seed = 0; seed < 100; ++seed) {
    Gaussian random(11000 + static_cast<std::uint64_t>(seed));
    std::vector<double> x(200), e(200);
    for (std::size_t i = 0; i < 200; ++i) {
      x[i] = -1.0 + 2.0 * static_cast<double>(i) / 199.0;
      e[i] = 4.0 * (x[i] * x[i] - 1.0 / 3.0) + random.next();
    }
    const ResidualDiagnostics d = diagnose(e, x, x, false);
    flagged += d.runs.rejects && d.runs.statistic < 0.0 && contains(d.verdict, "systematic misfit");
  }
  std::cout << "quadratic trend of 1.19 sigma rms, n = 200: runs test flags " << flagged << " of 100\n";
  EXPECT_GE(flagged, 95);
}

// ------------------------------------------------------------------------- difference_noise_sigma

TEST(DiagnosticsNoiseSigma, IgnoresASmoothTrend) {
  Gaussian random(21);
  std::vector<double> x(500), e(500);
  for (std::size_t i = 0; i < 500; ++i) {
    x[i] = 10.0 * static_cast<double>(i) / 499.0;
    e[i] = 5.0 * std::sin(x[i]) + 2.0 * random.next();
  }
  EXPECT_NEAR(difference_noise_sigma(e, x), 2.0, 0.2);
}

TEST(DiagnosticsNoiseSigma, HandlesUnevenSpacingInAnyRowOrder) {
  Gaussian random(22);
  std::vector<double> x(500), e(500);
  for (std::size_t i = 0; i < 500; ++i) x[i] = 10.0 * random.uniform() * random.uniform();  // dense near 0, unsorted
  for (std::size_t i = 0; i < 500; ++i) e[i] = 5.0 * std::sin(x[i]) + 2.0 * random.next();
  EXPECT_NEAR(difference_noise_sigma(e, x), 2.0, 0.2);
}

TEST(DiagnosticsNoiseSigma, TiedInputsAndTooFewRows) {
  // Three rows at one x: the middle one is compared with the mean of its neighbours.
  const double sigma = difference_noise_sigma({1.0, 0.0, 1.0}, {2.0, 2.0, 2.0});
  EXPECT_NEAR(sigma, std::sqrt(1.0 / 1.5), 1e-15);
  EXPECT_TRUE(std::isnan(difference_noise_sigma({1.0, 2.0}, {0.0, 1.0})));
}

// ------------------------------------------------------------------------------------ edge cases

TEST(DiagnosticsEdgeCases, ThreeRowsTestNothing) {
  const ResidualDiagnostics d = diagnose({0.1, -0.2, 0.3}, {0.0, 1.0, 2.0}, {1.0, 2.0, 3.0}, true);
  for (const TestResult* t : {&d.runs, &d.ljung_box, &d.durbin_watson, &d.normality, &d.heteroscedasticity_input,
                              &d.heteroscedasticity_fitted, &d.spectral_peak}) {
    EXPECT_FALSE(t->applicable) << t->name;
    EXPECT_FALSE(t->rejects) << t->name;
    EXPECT_TRUE(std::isnan(t->statistic) && std::isnan(t->p_value)) << t->name;
    EXPECT_TRUE(contains(t->detail, "at least")) << t->name << ": " << t->detail;
  }
  EXPECT_EQ(d.structure_tests, 0u);
  EXPECT_TRUE(d.white);
  EXPECT_TRUE(contains(d.verdict, "white: no structure test applies")) << d.verdict;
  EXPECT_EQ(d.autocorrelation.size(), 3u);  // lags 0..n−1 for plots
  EXPECT_EQ(d.noise_remarks, "none");
}

TEST(DiagnosticsEdgeCases, ConstantInputLeavesHeteroscedasticityNotApplicable) {
  Gaussian random(31);
  const std::vector<double> e = white_noise(50, 1.0, random);
  const std::vector<double> x(50, 4.2);
  const ResidualDiagnostics d = diagnose(e, x, x, false);
  EXPECT_FALSE(d.heteroscedasticity_input.applicable);
  EXPECT_EQ(d.heteroscedasticity_input.detail, "constant input: nothing to regress on");
  EXPECT_FALSE(d.heteroscedasticity_fitted.applicable);
  EXPECT_EQ(d.heteroscedasticity_fitted.detail, "constant fitted value: nothing to regress on");
  EXPECT_TRUE(d.runs.applicable);
  EXPECT_FALSE(d.spectral_peak.applicable);
  EXPECT_EQ(d.spectral_peak.detail, "not a time series");
  EXPECT_EQ(d.structure_tests, 2u);
}

TEST(DiagnosticsEdgeCases, AllZeroResidualIsAPerfectFit) {
  const std::vector<double> zero(100, 0.0);
  const std::vector<double> t = uniform_times(100, 0.01);
  const ResidualDiagnostics d = diagnose(zero, t, t, true);
  for (const TestResult* r : {&d.runs, &d.ljung_box, &d.durbin_watson, &d.normality, &d.heteroscedasticity_input,
                              &d.heteroscedasticity_fitted, &d.spectral_peak}) {
    EXPECT_FALSE(r->applicable) << r->name;
    EXPECT_FALSE(r->detail.empty()) << r->name;
  }
  EXPECT_TRUE(d.white);
  EXPECT_EQ(d.structure_tests, 0u);
  EXPECT_TRUE(contains(d.verdict, "white: the residual is exactly zero")) << d.verdict;
  EXPECT_EQ(d.noise_remarks, "none");
  EXPECT_TRUE(d.autocorrelation.empty());
  EXPECT_TRUE(std::isnan(d.dominant_frequency_hz));
  const nlohmann::json j = d.to_json();
  EXPECT_TRUE(j["white"].get<bool>());
  EXPECT_TRUE(j["dominant_frequency_hz"].is_null());
  EXPECT_TRUE(j["tests"]["runs"]["statistic"].is_null());
}

TEST(DiagnosticsEdgeCases, AllPositiveResidualIsFlaggedAsAnOffset) {
  Gaussian random(41);
  std::vector<double> e(30);
  for (double& v : e) v = 1.0 + 0.1 * random.next();  // never crosses zero
  const std::vector<double> x = uniform_times(30, 1.0);
  const ResidualDiagnostics d = diagnose(e, x, x, false);
  ASSERT_TRUE(d.runs.applicable);
  EXPECT_DOUBLE_EQ(d.runs.p_value, std::ldexp(1.0, -29));
  EXPECT_TRUE(d.runs.rejects);
  EXPECT_FALSE(d.white);
  EXPECT_TRUE(contains(d.verdict, "all residuals positive")) << d.verdict;
}

TEST(DiagnosticsEdgeCases, JsonAndReportCarryEveryTest) {
  const std::vector<double> t = uniform_times(kResidual.size(), 0.1);
  const ResidualDiagnostics d = diagnose(kResidual, t, reference_fitted(t), false);
  const nlohmann::json j = d.to_json();
  for (const char* name : {"runs", "ljung_box", "durbin_watson", "normality", "heteroscedasticity_input",
                           "heteroscedasticity_fitted", "spectral_peak"}) {
    ASSERT_TRUE(j["tests"].contains(name)) << name;
    for (const char* field : {"statistic", "p_value", "level", "rejects", "applicable", "detail"}) {
      EXPECT_TRUE(j["tests"][name].contains(field)) << name << "." << field;
    }
    EXPECT_TRUE(contains(d.report(), name)) << name;
  }
  EXPECT_DOUBLE_EQ(j["tests"]["ljung_box"]["p_value"].get<double>(), d.ljung_box.p_value);
  EXPECT_TRUE(j["tests"]["spectral_peak"]["p_value"].is_null());  // not a time series
  EXPECT_TRUE(j["dominant_power_fraction"].is_null());
  EXPECT_EQ(j["verdict"].get<std::string>(), d.verdict);
  EXPECT_EQ(j["autocorrelation"].size(), 21u);
  const std::string report = d.report();
  EXPECT_EQ(std::count(report.begin(), report.end(), '\n'), 11);  // title, header, 7 tests, verdict, noise
}

// A million samples: O(n log n) by design (Bluestein FFT of length 2^21 here); speed is not a unit
// test's business (about 0.3 s on the development machine, measured by hand).
TEST(DiagnosticsEdgeCases, MillionUniformSamples) {
  constexpr std::size_t kN = 1000000;
  Gaussian random(51);
  const std::vector<double> t = uniform_times(kN, 1e-4);
  std::vector<double> e = white_noise(kN, 1.0, random);
  for (std::size_t i = 0; i < kN; ++i) e[i] += 0.05 * std::sin(2.0 * kPi * 54.1 * t[i]);
  const ResidualDiagnostics d = diagnose(e, t, t, true);
  EXPECT_TRUE(d.spectral_peak.rejects);
  EXPECT_NEAR(d.dominant_frequency_hz, 54.1, 0.01);
  EXPECT_TRUE(contains(d.verdict, "periodic at 54.1 Hz")) << d.verdict;
}

}  // namespace
}  // namespace fitbench::diagnostics
