// Values in mm (a power of ten of the SI unit) read and written so every double survives the trip
// bit for bit: the basis of `daq export` reproducing a run exactly (issue 18).
#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

#include "rigtwin/daq/decimal_unit.hpp"

namespace rigtwin::daq {
namespace {

std::string in_unit(double v_si, int exp10) {
  std::string s;
  append_decimal_in_unit(s, v_si, exp10);
  return s;
}

TEST(DecimalUnit, ReadsTheDecimalTheFieldSpellsShiftedNotAProductOfTwoRoundings) {
  // 0.0123 mm is the double nearest to 1.23e-5, whatever fl(0.0123) * 1e-3 would give.
  EXPECT_EQ(parse_decimal_in_unit("0.0123", -3), 1.23e-5);
  EXPECT_EQ(parse_decimal_in_unit("1.5e2", -3), 0.15);
  EXPECT_EQ(parse_decimal_in_unit("+2E-1", -3), 2e-4);
  EXPECT_EQ(parse_decimal_in_unit("-0.5", -3), -5e-4);
  EXPECT_TRUE(std::signbit(*parse_decimal_in_unit("-0", -3)));
  EXPECT_EQ(parse_decimal_in_unit("7", 0), 7.0);
  EXPECT_FALSE(parse_decimal_in_unit("0.2x", -3));
  EXPECT_FALSE(parse_decimal_in_unit("", -3));
  EXPECT_FALSE(parse_decimal_in_unit("1e", -3));
  EXPECT_TRUE(std::isinf(*parse_decimal_in_unit("inf", -3)));
  EXPECT_FALSE(parse_decimal_in_unit("1e-400", -3));  // out of range, as model::parse_number says
  EXPECT_EQ(parse_decimal_in_unit("1e310", -3), 1e307);  // out of range in mm, not in m
}

TEST(DecimalUnit, WritesTheShortestMillimetreText) {
  EXPECT_EQ(in_unit(1.23e-5, -3), "0.0123");
  EXPECT_EQ(in_unit(-5e-4, -3), "-0.5");
  EXPECT_EQ(in_unit(1e-3, -3), "1");
  EXPECT_EQ(in_unit(0.25, -3), "250");
  EXPECT_EQ(in_unit(0.0, -3), "0");
  EXPECT_EQ(in_unit(-0.0, -3), "-0");
  EXPECT_EQ(in_unit(1e-20, -3), "1e-17");
  EXPECT_EQ(in_unit(std::numeric_limits<double>::quiet_NaN(), -3), "");
}

TEST(DecimalUnit, EveryDoubleRoundTripsBitForBit) {
  // Random bit patterns over the whole range, and displacement-sized values (|x| < 1 cm), where the
  // old fl(fl(text) * 1e-3) read missed about 2 % of the doubles.
  std::mt19937_64 rng(18);
  std::uniform_real_distribution<double> metres(-1e-2, 1e-2);
  int missed_by_product = 0;
  for (int i = 0; i < 200000; ++i) {
    double v = metres(rng);
    if (i % 2 == 1) {
      v = std::bit_cast<double>(rng());
      if (!std::isfinite(v)) continue;
    }
    for (const int exp10 : {-3, 0, -6, 3}) {
      const std::string text = in_unit(v, exp10);
      const auto back = parse_decimal_in_unit(text, exp10);
      ASSERT_TRUE(back) << text;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(*back), std::bit_cast<std::uint64_t>(v)) << text << " exp10 " << exp10;
    }
    if (i % 2 == 0) {
      // The shortest mm text of v * 1e3, read the old way, often lands one ulp away.
      const double mm = v * 1e3;
      char buf[64];
      const auto r = std::to_chars(buf, buf + sizeof buf, mm);
      double mm_back = 0.0;
      std::from_chars(buf, r.ptr, mm_back);
      if (mm_back * 1e-3 != v) ++missed_by_product;
    }
  }
  EXPECT_GT(missed_by_product, 100);  // why the exponent is shifted in the text (decimal_unit.hpp)
}

}  // namespace
}  // namespace rigtwin::daq
