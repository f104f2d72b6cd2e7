// Sine kinematics (seed paper Eq. 1, 15, 16) and vibration intensity (Eq. 17).
#include "rigtwin/model/kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rigtwin::model {
namespace {

TEST(Kinematics, IntensityForOneMillimetreAtThirtyHertzIsEq17) {
  // Eq. 17 by hand: Gamma = 1e-3 m * (2 pi 30 Hz)^2 / 9.80665 m/s^2
  //                       = 1e-3 * 35530.5758 / 9.80665 = 3.62311.
  EXPECT_NEAR(vibration_intensity(1e-3, 30.0), 3.6231104, 1e-6);
  // With g = 9.81 m/s^2, as often rounded in papers: 3.62187.
  EXPECT_NEAR(vibration_intensity(1e-3, 30.0, 9.81), 3.6218732, 1e-6);
  const SineMotion s{1e-3, 30.0, 0.4};
  EXPECT_DOUBLE_EQ(s.intensity(), vibration_intensity(1e-3, 30.0));
}

TEST(Kinematics, PeaksAreAOmegaAndAOmegaSquared) {
  const SineMotion s{0.5e-3, 20.0, 0.0};
  const double w = 2.0 * kPi * 20.0;
  EXPECT_DOUBLE_EQ(s.angular_frequency_rad_s(), w);
  EXPECT_NEAR(s.peak_velocity_m_s(), w * 0.5e-3, 1e-15);
  EXPECT_NEAR(s.peak_acceleration_m_s2(), w * w * 0.5e-3, 1e-12);
  // Eq. 16 at t = 0, phi = 0: v = 2 pi f A (the peak).
  EXPECT_NEAR(s.velocity_m_s(0.0), s.peak_velocity_m_s(), 1e-15);
  // Quarter period: S = A, v = 0, a = -A w^2.
  const double t = 0.25 / 20.0;
  EXPECT_NEAR(s.displacement_m(t), 0.5e-3, 1e-15);
  EXPECT_NEAR(s.velocity_m_s(t), 0.0, 1e-12);
  EXPECT_NEAR(s.acceleration_m_s2(t), -w * w * 0.5e-3, 1e-9);
}

TEST(Kinematics, DerivativesMatchCentralFiniteDifferences) {
  // v = dS/dt (Eq. 16 from Eq. 15) and a = dv/dt. A central difference with step h has
  // truncation error A w^3 h^2 / 6 ~ 1.4e-7 relative to v_peak for w = 2 pi 35, h = 1e-6 s.
  const SineMotion s{1.3e-3, 35.0, 1.1};
  const double h = 1e-6;
  for (double t : {0.0, 0.0031, 0.0172, 0.5, 1.234}) {
    const double v_fd = (s.displacement_m(t + h) - s.displacement_m(t - h)) / (2.0 * h);
    const double a_fd = (s.velocity_m_s(t + h) - s.velocity_m_s(t - h)) / (2.0 * h);
    EXPECT_NEAR(s.velocity_m_s(t), v_fd, 1e-6 * s.peak_velocity_m_s()) << "t=" << t;
    EXPECT_NEAR(s.acceleration_m_s2(t), a_fd, 1e-6 * s.peak_acceleration_m_s2()) << "t=" << t;
  }
}

TEST(Kinematics, PhaseShiftsTheWave) {
  const SineMotion s{1e-3, 10.0, kPi / 2.0};
  EXPECT_NEAR(s.displacement_m(0.0), 1e-3, 1e-15);  // sin(pi/2)
}

TEST(Kinematics, TableAndRigHoldIndependentAxes) {
  RigMotion rig;
  rig.table(Table::middle).axis(Axis::z) = {2e-3, 15.0, 0.0};
  rig.table(Table::middle).axis(Axis::x) = {1e-3, 30.0, 0.0};
  const double t = 0.01;
  const auto pos = rig.table(Table::middle).displacement_m(t);
  EXPECT_NEAR(pos[2], 2e-3 * std::sin(2.0 * kPi * 15.0 * t), 1e-15);
  EXPECT_NEAR(pos[0], 1e-3 * std::sin(2.0 * kPi * 30.0 * t), 1e-15);
  EXPECT_EQ(pos[1], 0.0);
  const auto vel = rig.table(Table::middle).velocity_m_s(t);
  EXPECT_NEAR(vel[2], 2e-3 * 2.0 * kPi * 15.0 * std::cos(2.0 * kPi * 15.0 * t), 1e-12);
  EXPECT_EQ(rig.table(Table::top).displacement_m(t)[2], 0.0);
}

TEST(Kinematics, NamesRoundTrip) {
  for (Axis a : kAxes) EXPECT_EQ(parse_axis(to_string(a)), a);
  for (Table t : kTables) EXPECT_EQ(parse_table(to_string(t)), t);
  EXPECT_EQ(to_string(Table::bottom), "bottom");
  EXPECT_FALSE(parse_axis("w").has_value());
  EXPECT_FALSE(parse_table("Top").has_value());
}

}  // namespace
}  // namespace rigtwin::model
