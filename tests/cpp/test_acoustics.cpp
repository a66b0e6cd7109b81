#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "pretouch/acoustics/pipe.hpp"

using namespace pretouch::acoustics;
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(Acoustics, FreeSpaceQuarterWave) {
  PipeGeometry g;  // L = 5 mm, a = 2.5 mm, unflanged
  const double l_eff = 5e-3 + 0.6133 * 2.5e-3;
  EXPECT_NEAR(resonance_frequency(g, kInf), 343.2 / (4 * l_eff), 1e-9);
  EXPECT_DOUBLE_EQ(effective_length(g, kInf), l_eff);
}

TEST(Acoustics, EndCorrectionsOrderedAndFiniteFlangeInterpolates) {
  PipeGeometry g;
  g.termination = Termination::Unflanged;
  const double unflanged = radiation_end_correction(g);
  g.termination = Termination::InfiniteFlange;
  const double flanged = radiation_end_correction(g);
  g.termination = Termination::BaffledPiston;
  const double piston = radiation_end_correction(g);
  EXPECT_LT(unflanged, flanged);
  EXPECT_LT(flanged, piston);
  EXPECT_NEAR(piston / g.radius, 8.0 / (3.0 * M_PI), 1e-12);
  g.termination = Termination::FiniteFlange;
  g.flange_radius = g.radius;  // no flange at all
  EXPECT_NEAR(radiation_end_correction(g), unflanged, 1e-15);
  g.flange_radius = 1e6 * g.radius;  // effectively infinite
  EXPECT_NEAR(radiation_end_correction(g), flanged, 1e-9);
}

TEST(Acoustics, ObstacleCorrectionMatchesEquation36) {
  // Hand evaluation of eq. (3.6) at h = a = 2.5 mm, w = 0.5 mm, d = 10 mm.
  const double a = 2.5e-3, w = 0.5e-3, h = 2.5e-3, d = 10e-3;
  const double expected =
      a / (3.5 * 1.0 * std::pow(1.0 + 3 * w / a, -0.4) + 30 * std::pow(h / d, 2.6));
  EXPECT_NEAR(obstacle_end_correction(h, a, w, d), expected, 1e-15);
  EXPECT_EQ(obstacle_end_correction(kInf, a, w, d), 0.0);
}

TEST(Acoustics, FrequencyRisesWithDistanceAndInverts) {
  PipeGeometry g;
  double previous = 0.0;
  for (double h = 0.1e-3; h < 20e-3; h *= 1.3) {
    const double f = resonance_frequency(g, h);
    EXPECT_GT(f, previous);
    previous = f;
    EXPECT_NEAR(distance_from_frequency(g, f) / h, 1.0, 1e-9);
  }
  EXPECT_THROW(distance_from_frequency(g, resonance_frequency(g, kInf) + 1.0), std::invalid_argument);
  EXPECT_THROW(distance_from_frequency(g, -5.0), std::invalid_argument);
}

TEST(Acoustics, RejectsBadGeometryNamingTheField) {
  PipeGeometry g;
  g.radius = -1.0;
  try {
    resonance_frequency(g, 1e-3);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("radius"), std::string::npos);
  }
  EXPECT_THROW(obstacle_end_correction(0.0, 1e-3, 0.0, kInf), std::invalid_argument);
  EXPECT_THROW(obstacle_end_correction(std::nan(""), 1e-3, 0.0, kInf), std::invalid_argument);
}

TEST(Acoustics, DesignChecks) {
  PipeGeometry g;
  EXPECT_TRUE(check_design(g, kInf).plane_wave);
  EXPECT_FALSE(check_design(g, kInf).lumped_element);
  PipeGeometry fat = g;
  // ka at f0 is (pi/2) a / L_eff, so only a pipe much shorter than its radius breaks the
  // plane-wave limit: L = 1 mm, a = 20 mm gives L_eff = 13.3 mm and ka = 2.37.
  fat.radius = 20e-3;
  fat.length = 1e-3;
  const DesignCheck c = check_design(fat, kInf);
  EXPECT_FALSE(c.plane_wave);
  EXPECT_NEAR(c.ka, M_PI / 2 * fat.radius / effective_length(fat, kInf), 1e-12);
  EXPECT_TRUE(c.lumped_element);  // L << end correction
  EXPECT_EQ(c.warnings.size(), 2u);
  EXPECT_NEAR(c.kl, 2 * M_PI * c.frequency / g.speed_of_sound * fat.length, 1e-12);
}
