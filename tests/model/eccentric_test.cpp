// Eccentric setting -> amplitude: calibration table, its fit, and A ~= m e / M.
#include "rigtwin/model/eccentric.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "rigtwin/model/error.hpp"

namespace rigtwin::model {
namespace {

EccentricCalibration three_point_table() {
  // Given out of order on purpose; the table sorts by setting.
  return EccentricCalibration({{50.0, {1.0e-3, 1.1e-3, 2.0e-3}},
                               {0.0, {0.0, 0.0, 0.0}},
                               {100.0, {2.0e-3, 2.3e-3, 3.0e-3}}},
                              5.0);
}

TEST(Eccentric, InterpolatesLinearlyBetweenSettings) {
  const auto cal = three_point_table();
  EXPECT_DOUBLE_EQ(cal.reference_load_kg(), 5.0);
  ASSERT_EQ(cal.points().size(), 3U);
  EXPECT_EQ(cal.points()[0].setting, 0.0);
  // At the rows: the rows.
  EXPECT_DOUBLE_EQ(cal.amplitude_m(50.0, Axis::y), 1.1e-3);
  EXPECT_DOUBLE_EQ(cal.amplitude_m(100.0, Axis::z), 3.0e-3);
  EXPECT_DOUBLE_EQ(cal.amplitude_m(0.0, Axis::x), 0.0);
  // Between: 25 is halfway 0 -> 50; 75 halfway 50 -> 100.
  EXPECT_NEAR(cal.amplitude_m(25.0, Axis::x), 0.5e-3, 1e-15);
  EXPECT_NEAR(cal.amplitude_m(75.0, Axis::y), 0.5 * (1.1e-3 + 2.3e-3), 1e-15);
  EXPECT_NEAR(cal.amplitude_m(60.0, Axis::z), 2.0e-3 + 0.2 * 1.0e-3, 1e-15);
}

TEST(Eccentric, RefusesToExtrapolate) {
  const auto cal = three_point_table();
  try {
    (void)cal.amplitude_m(100.5, Axis::x);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "setting");
    EXPECT_NE(std::string(e.what()).find("[0, 100]"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)cal.amplitude_m(-1.0, Axis::x), InputError);
  EXPECT_THROW((void)EccentricCalibration{}.amplitude_m(0.0, Axis::x), InputError);
}

TEST(Eccentric, RejectsBadPointsByName) {
  try {
    EccentricCalibration({{0.0, {0.0, 0.0, 0.0}}, {10.0, {1e-3, -1e-3, 0.0}}}, 1.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "points[1].amplitude_m.y");
  }
  EXPECT_THROW(EccentricCalibration({{10.0, {0, 0, 0}}, {10.0, {0, 0, 0}}}, 1.0), InputError);
  EXPECT_THROW(EccentricCalibration({}, 1.0), InputError);
  EXPECT_THROW(EccentricCalibration({{10.0, {0, 0, 0}}}, -1.0), InputError);
}

TEST(Eccentric, FitAveragesRepeatedMeasurements) {
  std::vector<EccentricMeasurement> ms;
  for (double setting : {20.0, 80.0}) {
    for (Axis a : kAxes) {
      const double base = setting * 1e-5 * (1.0 + static_cast<double>(static_cast<int>(a)));
      ms.push_back({setting, a, base * 0.98});
      ms.push_back({setting, a, base * 1.02});
    }
  }
  const auto cal = fit_eccentric_calibration(ms, 3.0);
  ASSERT_EQ(cal.points().size(), 2U);
  EXPECT_NEAR(cal.amplitude_m(20.0, Axis::x), 20.0e-5, 1e-15);
  EXPECT_NEAR(cal.amplitude_m(80.0, Axis::z), 3.0 * 80.0e-5, 1e-15);
  EXPECT_NEAR(cal.amplitude_m(50.0, Axis::y), 2.0 * 50.0e-5, 1e-15);  // linear data, linear table
}

TEST(Eccentric, FitNeedsEveryAxisAtEverySetting) {
  const std::vector<EccentricMeasurement> ms{{20.0, Axis::x, 1e-4}, {20.0, Axis::y, 1e-4}};
  try {
    (void)fit_eccentric_calibration(ms, 3.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("axis z"), std::string::npos) << e.what();
  }
}

TEST(Eccentric, FreeTableAmplitudeIsMeOverM) {
  // 0.2 kg at 10 mm eccentricity on a 40 kg table: A = 0.2 * 0.01 / 40 = 50 um.
  EXPECT_NEAR(exciter_amplitude_m(0.2, 0.01, 40.0), 50e-6, 1e-18);
  // F = m e w^2 = 0.2 * 0.01 * (2 pi 30)^2 = 71.061 N.
  EXPECT_NEAR(exciter_force_n(0.2, 0.01, 30.0), 71.0611515, 1e-6);
  try {
    (void)exciter_amplitude_m(0.2, 0.01, 0.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "moving_mass_kg");
  }
}

}  // namespace
}  // namespace rigtwin::model
