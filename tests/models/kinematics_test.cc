// The design relations of kinematics.h against the numbers checked in ../shared/notes/models.md §3.
#include "fitbench/models/kinematics.h"

#include <cmath>

#include <gtest/gtest.h>

namespace fitbench::models::kinematics {
namespace {

constexpr double kDeg = 180.0 / kPi;

// 004 Table 2.
std::vector<Harmonic> table2() { return {{0.074, 0.0}, {0.519, -0.49}, {0.585, -1.33}}; }

TEST(Kinematics, CamPhasorsReproduce004Table3) {
  const auto cams = cam_from_link_harmonics(table2());
  ASSERT_EQ(cams.size(), 3u);
  // Checked: λ2 = 0.455, δ2 = −0.567, λ3 = 0.454, δ3 = −2.348; link 1 is its own cam.
  EXPECT_DOUBLE_EQ(cams[0].amplitude, 0.074);
  EXPECT_DOUBLE_EQ(cams[0].phase_rad, 0.0);
  EXPECT_NEAR(cams[1].amplitude, 0.455, 0.0005);
  EXPECT_NEAR(cams[1].phase_rad, -0.567, 0.0005);
  EXPECT_NEAR(cams[2].amplitude, 0.454, 0.0005);
  EXPECT_NEAR(cams[2].phase_rad, -2.348, 0.0005);
  // Table 3 as printed (h/L = 11.8/26 and 6.3/14) to its rounding.
  EXPECT_NEAR(cams[1].amplitude, 11.8 / 26.0, 0.002);
  EXPECT_NEAR(cams[2].amplitude, 6.3 / 14.0, 0.005);
}

TEST(Kinematics, CamPhasorsInvertTheChain) {
  // Summing the cam phasors gives the links back.
  const auto links = table2();
  const auto cams = cam_from_link_harmonics(links);
  double re = 0.0, im = 0.0;
  for (std::size_t j = 0; j < cams.size(); ++j) {
    re += cams[j].amplitude * std::cos(cams[j].phase_rad);
    im += cams[j].amplitude * std::sin(cams[j].phase_rad);
    EXPECT_NEAR(std::hypot(re, im), links[j].amplitude, 1e-15);
    EXPECT_NEAR(std::atan2(im, re), links[j].phase_rad, 1e-15);
  }
}

TEST(Kinematics, HeaveOfTheFinJointMatches004Eq17) {
  // Checked: 56.8 mm, −0.429 rad, pitch–heave phase 51.6°.
  const Harmonic h = heave_fundamental(table2(), 2, 0.1);
  EXPECT_NEAR(h.amplitude, 0.0568, 0.00005);
  EXPECT_NEAR(h.phase_rad, -0.429, 0.0005);
  EXPECT_NEAR(wrap_angle(h.phase_rad - (-1.33)) * kDeg, 51.6, 0.05);
}

TEST(Kinematics, HeaveFundamentalIsExactForOneSmallLink) {
  // d sin(A sin φ) has fundamental 2 d J1(A); for small A, d A (1 − A²/8).
  const Harmonic h = heave_fundamental({{1e-3, 0.3}}, 1, 0.2);
  EXPECT_NEAR(h.amplitude, 0.2 * 1e-3 * (1 - 1e-6 / 8), 1e-15);
  EXPECT_NEAR(h.phase_rad, 0.3, 1e-12);
  EXPECT_NEAR(heave_fundamental({{0.5, 0.0}}, 1, 1.0).amplitude, 2 * std::cyl_bessel_j(1.0, 0.5), 1e-14);
}

TEST(Kinematics, WireTailLeverArmMatches002Table2) {
  // Checked: a1 = 0.0401 m gives k = 0.507 rad (29.0°), a2 = 0.0325 m gives k = 0.894 rad (51.2°).
  EXPECT_NEAR(wire_tail_amplitude_rad(0.0401, 0.1309, 0.07), 0.50691, 0.00001);  // notes: 0.507
  EXPECT_NEAR(wire_tail_amplitude_rad(0.0401, 0.1309, 0.07) * kDeg, 29.0, 0.05);
  EXPECT_NEAR(wire_tail_amplitude_rad(0.0325, 0.1309, 0.1), 0.89350, 0.00001);  // notes: 0.894
  EXPECT_NEAR(wire_tail_amplitude_rad(0.0325, 0.1309, 0.1) * kDeg, 51.2, 0.05);
  EXPECT_NEAR(wire_tail_lever_arm_m(wire_tail_amplitude_rad(0.0401, 0.1309, 0.07), 0.1309, 0.07), 0.0401, 1e-15);
}

TEST(Kinematics, WrapAngleIsIntoMinusPiPi) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(-2.35 - 4 * kPi), -2.35, 1e-14);
}

}  // namespace
}  // namespace fitbench::models::kinematics
