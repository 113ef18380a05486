// Data-driven starting values for oscillatory models (src/models/signal_estimates.cc).
#include "fitbench/models/signal_estimates.h"

#include <cmath>
#include <cstdint>
#include <ostream>
#include <vector>

#include <gtest/gtest.h>

#include "fitbench/core/synth.h"
#include "../support/common.h"

namespace fitbench::models {
namespace {

using testing_support::kPi;

// Difference of two angles, wrapped into [−π, π].
double angle_difference(double a, double b) { return std::remainder(a - b, 2 * kPi); }

// Deterministic jitter in [−0.3, 0.3] sample steps (no library distribution: same on every machine).
double jitter(std::size_t i) { return 0.3 * (static_cast<double>((i * 7919) % 101) / 50.0 - 1.0); }

// ---------------------------------------------------------------- dominant_angular_frequency

struct SineCase {
  double omega;   // rad/s
  double dt;      // s
  std::size_t n;  // samples
  double offset;
  double noise;   // std. dev. of Gaussian noise, amplitude is 1
};

void PrintTo(const SineCase& c, std::ostream* os) {
  *os << "omega " << c.omega << " rad/s, " << c.n << " samples of " << c.dt << " s ("
      << c.omega * c.dt * static_cast<double>(c.n) / (2 * kPi) << " cycles), offset " << c.offset << ", noise "
      << c.noise;
}

class UniformSine : public testing::TestWithParam<SineCase> {};

// Periodogram path: within 0.5% for records of at least ~5 cycles.
TEST_P(UniformSine, PeakOfThePeriodogramWithinHalfAPercent) {
  const auto c = GetParam();
  std::vector<double> t, y;
  core::NormalSource noise(17);
  for (std::size_t i = 0; i < c.n; ++i) {
    const double ti = c.dt * static_cast<double>(i);
    t.push_back(ti);
    y.push_back(std::sin(c.omega * ti + 0.4) + c.offset + c.noise * noise.next());
  }
  const double w = dominant_angular_frequency(t, y);
  EXPECT_NEAR(w, c.omega, 0.005 * c.omega);
}

INSTANTIATE_TEST_SUITE_P(
    Frequencies, UniformSine,
    testing::Values(SineCase{2.0, 0.05, 1000, 0.0, 0.0},     // slow pendulum, 32 cycles
                    SineCase{2.0, 0.05, 1000, 3.0, 0.2},     //   with offset and noise
                    SineCase{40.0, 1e-3, 2000, 0.0, 0.0},    // 12.7 cycles
                    SineCase{40.0, 1e-3, 2000, -5.0, 0.0},   //   offset only
                    SineCase{40.0, 1e-3, 2000, 0.0, 0.3},    //   noise only
                    SineCase{54.0, 1e-3, 600, 0.0, 0.0},     // the IPMC record, 5.2 cycles
                    SineCase{54.0, 1e-3, 600, 0.1, 0.05},    //   with offset and noise
                    SineCase{300.0, 1e-3, 1000, 0.0, 0.0},   // 48 cycles
                    SineCase{300.0, 1e-3, 1000, 5.0, 0.1},   //   with offset and noise
                    SineCase{1500.0, 1e-4, 5000, 0.0, 0.0},  // 119 cycles
                    SineCase{1500.0, 1e-4, 5000, 2.0, 0.5}));

class JitteredSine : public testing::TestWithParam<SineCase> {};

// Non-uniform sampling: the zero-crossing path, within 2%.
TEST_P(JitteredSine, MeanSpacingOfZeroCrossingsWithinTwoPercent) {
  const auto c = GetParam();
  std::vector<double> t, y;
  for (std::size_t i = 0; i < c.n; ++i) {
    const double ti = c.dt * (static_cast<double>(i) + jitter(i));
    t.push_back(ti);
    y.push_back(std::sin(c.omega * ti + 0.4) + c.offset);
  }
  for (std::size_t i = 1; i < t.size(); ++i) ASSERT_LT(t[i - 1], t[i]);
  const double w = dominant_angular_frequency(t, y);
  EXPECT_NEAR(w, c.omega, 0.02 * c.omega);
}

INSTANTIATE_TEST_SUITE_P(Frequencies, JitteredSine,
                         testing::Values(SineCase{2.0, 0.05, 1000, 0.0, 0.0}, SineCase{2.0, 0.05, 1000, 3.0, 0.0},
                                         SineCase{10.0, 1e-3, 1000, 0.0, 0.0},  // 1.6 cycles, 3 crossings
                                         SineCase{40.0, 1e-3, 2000, -5.0, 0.0},
                                         SineCase{300.0, 1e-3, 1000, 0.0, 0.0},
                                         SineCase{300.0, 1e-3, 1000, 0.7, 0.0}));

TEST(DominantAngularFrequency, ZeroForAConstantWhoseMeanIsExact) {
  for (const double c : {0.0, 1.0, -4.0, 0.5}) {
    for (const std::size_t n : {4u, 50u, 600u}) {
      std::vector<double> t, tj, y(n, c);
      for (std::size_t i = 0; i < n; ++i) {
        t.push_back(0.01 * static_cast<double>(i));
        tj.push_back(0.01 * (static_cast<double>(i) + jitter(i)));
      }
      EXPECT_EQ(dominant_angular_frequency(t, y), 0.0) << "uniform, y = " << c << ", n = " << n;
      EXPECT_EQ(dominant_angular_frequency(tj, y), 0.0) << "jittered, y = " << c << ", n = " << n;
    }
  }
}

TEST(DominantAngularFrequency, ZeroForAConstantWhoseMeanIsInexact) {
  // The mean of n copies of 0.1 is not exactly 0.1 in binary floating point; the residue
  // y − mean(y) ~ 1e−17 is not an oscillation and must not produce a frequency.
  for (const double c : {0.1, 3.7, -2.3}) {
    for (const std::size_t n : {50u, 101u, 600u}) {
      std::vector<double> t, tj, y(n, c);
      for (std::size_t i = 0; i < n; ++i) {
        t.push_back(0.01 * static_cast<double>(i));
        tj.push_back(0.01 * (static_cast<double>(i) + jitter(i)));
      }
      EXPECT_EQ(dominant_angular_frequency(t, y), 0.0) << "uniform, y = " << c << ", n = " << n;
      EXPECT_EQ(dominant_angular_frequency(tj, y), 0.0) << "jittered, y = " << c << ", n = " << n;
    }
  }
}

// ---------------------------------------------------------------- estimate_damped_cosine

// y(t) = A e^{−σ (t − t0)} cos(ω_d (t − t0) + φ) + c on n uniform samples of [t0, t1].
struct RingDown {
  double amplitude, sigma, omega_d, phase, offset, t0, t1;
  std::size_t n;
};

void PrintTo(const RingDown& r, std::ostream* os) {
  *os << "A " << r.amplitude << ", sigma " << r.sigma << ", omega_d " << r.omega_d << ", phi " << r.phase
      << ", c " << r.offset << ", t in [" << r.t0 << ", " << r.t1 << "], " << r.n << " points";
}

void sample(const RingDown& r, std::vector<double>* t, std::vector<double>* y) {
  for (std::size_t i = 0; i < r.n; ++i) {
    const double ti = r.t0 + (r.t1 - r.t0) * static_cast<double>(i) / static_cast<double>(r.n - 1);
    const double tau = ti - r.t0;
    t->push_back(ti);
    y->push_back(r.amplitude * std::exp(-r.sigma * tau) * std::cos(r.omega_d * tau + r.phase) + r.offset);
  }
}

// Tolerances follow the estimator's own resolution: its final refinement steps are 0.02% of ω_d
// and 1.7% of σ, so on clean data ω_d lands within 3e-4 and σ within 1% (half a step plus the
// coupling between the two); amplitude and phase follow from the linear solve at that (σ, ω_d).
void expect_recovered(const DampedCosineEstimate& e, const RingDown& r) {
  EXPECT_TRUE(e.found);
  EXPECT_NEAR(e.omega_d_rad_s, r.omega_d, 3e-4 * r.omega_d);
  if (r.sigma > 0.0) {
    EXPECT_NEAR(e.sigma_1_s, r.sigma, 1e-2 * r.sigma);
  } else {
    EXPECT_NEAR(e.sigma_1_s, 0.0, 1e-3 * r.omega_d);
  }
  EXPECT_NEAR(e.amplitude, r.amplitude, 5e-3 * r.amplitude);
  EXPECT_NEAR(angle_difference(e.phase_rad, r.phase), 0.0, 5e-3);
  EXPECT_GT(e.phase_rad, -kPi);
  EXPECT_LE(e.phase_rad, kPi);
  EXPECT_NEAR(e.offset, r.offset, 1e-3 * r.amplitude);
}

class DampedCosine : public testing::TestWithParam<RingDown> {};

TEST_P(DampedCosine, RecoversTheParametersOfACleanRecord) {
  const auto r = GetParam();
  std::vector<double> t, y;
  sample(r, &t, &y);
  expect_recovered(estimate_damped_cosine(t, y), r);
}

INSTANTIATE_TEST_SUITE_P(
    RingDowns, DampedCosine,
    testing::Values(RingDown{1.0, 0.5, 10.0, 0.3, 0.2, 0.0, 10.0, 1000},      // moderate damping
                    RingDown{2.0, 7.56, 53.47, -1.0, 0.0, 0.0, 0.6, 600},     // the IPMC: zeta 0.14
                    RingDown{1e-3, 0.2, 3.0, 1.0, 0.5, 3.0, 20.0, 800},       // starts at t = 3 s, large offset
                    RingDown{1.0, 0.0, 10.0, 0.3, 0.2, 0.0, 10.0, 1000},      // no decay at all
                    RingDown{0.05, 0.02, 0.7, 2.5, -1.0, 100.0, 160.0, 600},  // pendulum, starts at 100 s
                    RingDown{3.0, 1.5, 20.0, -2.8, 0.0, -1.0, 1.0, 800}));    // negative start time

TEST(DampedCosineEstimate, EstimateRefersToTheFirstSampleNotToTimeZero) {
  // Written in absolute time: y = B e^{−σ t} cos(ω_d t + ψ) + c, sampled on [5, 15] s. At t0 = 5 s
  // the header's form has A = B e^{−σ t0} and φ = ω_d t0 + ψ.
  const double B = 2.0, sigma = 0.3, omega_d = 6.0, psi = 0.4, c = -0.1, t0 = 5.0;
  std::vector<double> t, y;
  for (std::size_t i = 0; i < 1000; ++i) {
    const double ti = t0 + 10.0 * static_cast<double>(i) / 999.0;
    t.push_back(ti);
    y.push_back(B * std::exp(-sigma * ti) * std::cos(omega_d * ti + psi) + c);
  }
  const auto e = estimate_damped_cosine(t, y);
  const RingDown at_t0{B * std::exp(-sigma * t0), sigma, omega_d, std::remainder(omega_d * t0 + psi, 2 * kPi), c, t0,
                       15.0, 1000};
  expect_recovered(e, at_t0);
  // Not the values at t = 0 (which would be B and ψ).
  EXPECT_GT(std::abs(e.amplitude - B), 0.5);
  EXPECT_GT(std::abs(angle_difference(e.phase_rad, psi)), 0.5);
}

TEST(DampedCosineEstimate, LongRecordIsSubsampledToMaxPoints) {
  const RingDown r{1.0, 0.3, 8.0, 0.5, 0.2, 0.0, 25.0, 2500};
  std::vector<double> t, y;
  sample(r, &t, &y);
  SCOPED_TRACE("2500 rows, max_points 100");
  expect_recovered(estimate_damped_cosine(t, y, 100), r);
}

TEST(DampedCosineEstimate, SubsamplingKeepsEveryStrideThRowFromTheFirst) {
  // 1000 rows and max_points 100: stride 10, the search sees rows 0, 10, 20, ... only. Corrupt every
  // other row with a bias of 1: the subsampled search must not see it, the full one must.
  const RingDown r{1.0, 0.3, 8.0, 0.5, 0.2, 0.0, 9.99, 1000};
  std::vector<double> t, y;
  sample(r, &t, &y);
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (i % 10 != 0) y[i] += 1.0;
  }
  const auto sub = estimate_damped_cosine(t, y, 100);
  SCOPED_TRACE("subsampled");
  expect_recovered(sub, r);
  const auto full = estimate_damped_cosine(t, y);  // default max_points: every row
  EXPECT_NEAR(full.offset, 0.2 + 0.9, 0.01);
}

void expect_no_oscillation_in_constant(double c) {
  std::vector<double> t, y(300, c);
  for (std::size_t i = 0; i < 300; ++i) t.push_back(0.01 * static_cast<double>(i));
  const auto e = estimate_damped_cosine(t, y);
  EXPECT_FALSE(e.found) << "y = " << c;
  EXPECT_NEAR(e.offset, c, 1e-12) << "y = " << c;
}

TEST(DampedCosineEstimate, ConstantWithExactMeanHasNoOscillationOnlyAnOffset) {
  for (const double c : {1.0, -4.0, 0.0}) expect_no_oscillation_in_constant(c);
}

TEST(DampedCosineEstimate, ConstantWithInexactMeanHasNoOscillationOnlyAnOffset) {
  // See DominantAngularFrequency.ZeroForAConstantWhoseMeanIsInexact: a flat 0.1 V sensor signal.
  for (const double c : {0.1, 3.7}) expect_no_oscillation_in_constant(c);
}

TEST(DampedCosineEstimate, TooFewRowsGiveOnlyTheMean) {
  const auto e = estimate_damped_cosine({0.0, 1.0, 2.0}, {1.0, 2.0, 6.0});
  EXPECT_FALSE(e.found);
  EXPECT_DOUBLE_EQ(e.offset, 3.0);
  const auto empty = estimate_damped_cosine({}, {});
  EXPECT_FALSE(empty.found);
  EXPECT_EQ(empty.offset, 0.0);
}

}  // namespace
}  // namespace fitbench::models

namespace fitbench::models {
namespace {

// Noise near the mean must not add crossings on the non-uniform path (hysteresis).
TEST(JitteredNoisySine, HysteresisKeepsTheZeroCrossingEstimateWithinTwoPercent) {
  for (const double noise_level : {0.05, 0.1, 0.2}) {
    std::vector<double> t, y;
    core::NormalSource noise(5);
    for (std::size_t i = 0; i < 2000; ++i) {
      const double ti = 0.01 * (static_cast<double>(i) + 0.3 * (static_cast<double>((i * 7919) % 101) / 50.0 - 1.0));
      t.push_back(ti);
      y.push_back(std::sin(3.0 * ti + 0.4) + 0.5 + noise_level * noise.next());
    }
    EXPECT_NEAR(dominant_angular_frequency(t, y), 3.0, 0.06) << "noise " << noise_level;
  }
}

}  // namespace
}  // namespace fitbench::models
