#include "fitbench/models/sin_cos.h"

#include <cmath>
#include <cstring>
#include <random>

#include <ceres/jet.h>
#include <gtest/gtest.h>

namespace fitbench::models {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// sin_cos gives std::sin's and std::cos's values to the bit (the models rely on it: a free response
// computed with it must equal the one computed with two calls), over arguments of every size.
TEST(SinCos, SameBitsAsSinAndCos) {
  std::mt19937_64 random(7);
  int differ = 0;
  for (double scale : {1e-8, 1e-3, 1.0, 30.0, 1e3, 1e6, 1e12, 1e300}) {
    std::uniform_real_distribution<double> uniform(-scale, scale);
    for (int i = 0; i < 20000; ++i) {
      const double x = uniform(random);
      double s = 0.0, c = 0.0;
      sin_cos(x, &s, &c);
      if (!same_bits(s, std::sin(x)) || !same_bits(c, std::cos(x))) ++differ;
    }
  }
  for (double x : {0.0, -0.0, 1e-320, 3.141592653589793, 1.5707963267948966}) {
    double s = 0.0, c = 0.0;
    sin_cos(x, &s, &c);
    EXPECT_TRUE(same_bits(s, std::sin(x)) && same_bits(c, std::cos(x))) << x;
  }
  EXPECT_EQ(differ, 0);
}

TEST(SinCos, JetsEqualCeresSinAndCos) {
  using J = ceres::Jet<double, 3>;
  for (double a : {-40.0, -0.3, 0.0, 0.7, 2.5, 1e5}) {
    J x(a, 1);
    x.v[0] = 0.25;
    x.v[2] = -3.0;
    J s, c;
    sin_cos(x, &s, &c);
    const J s_ref = sin(x), c_ref = cos(x);
    EXPECT_TRUE(same_bits(s.a, s_ref.a) && same_bits(c.a, c_ref.a)) << a;
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(same_bits(s.v[k], s_ref.v[k]) && same_bits(c.v[k], c_ref.v[k])) << a << " d" << k;
    }
  }
}

}  // namespace
}  // namespace fitbench::models
