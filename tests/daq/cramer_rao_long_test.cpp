// Long-labelled (excluded from the default suite): the Cramer-Rao comparison of
// cramer_rao_test.cpp with 2000 seeds per case and three signal shapes (low SNR, short record).
#include "crb_monte_carlo.hpp"

namespace rigtwin::daq {
namespace {

using test::CrbCase;
using test::SineTruth;

TEST(LongSineCramerRao, ManySeedsSeveralCases) {
  const std::vector<std::pair<CrbCase, std::string>> cases{
      {{SineTruth{0.5e-3, 123.4, 0.7, 0.2e-3}, 5000.0, 1000, 0.05e-3}, "N=1000 eta=50"},
      {{SineTruth{1e-3, 48.7, -2.0, 0.0}, 5000.0, 5000, 0.5e-3}, "N=5000 eta=2"},
      {{SineTruth{1e-3, 49.9, 3.0, 1e-3}, 1000.0, 200, 0.02e-3}, "N=200 eta=1250 (10 cycles)"},
  };
  for (const auto& [c, label] : cases) test::check_ratios(test::monte_carlo(c, 2000), label + " 2000 seeds");
}

}  // namespace
}  // namespace rigtwin::daq
