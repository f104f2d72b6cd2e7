// Equality of size distributions (psd_equal.hpp).
#include "rigtwin/sim/psd_equal.hpp"

#include <type_traits>
#include <variant>

namespace rigtwin::model {
namespace {

struct SameParameters {
  template <class A, class B>
  bool operator()(const A& inA, const B& inB) const noexcept {
    if constexpr (!std::is_same_v<A, B>) {
      return false;
    } else if constexpr (std::is_same_v<A, MonoSize>) {
      return inA.diameter_m == inB.diameter_m;
    } else if constexpr (std::is_same_v<A, GaussianSize>) {
      return inA.mean_m == inB.mean_m && inA.std_m == inB.std_m;
    } else if constexpr (std::is_same_v<A, LogNormalSize>) {
      return inA.geometric_mean_m == inB.geometric_mean_m && inA.geometric_std == inB.geometric_std;
    } else {
      return inA.diameter_m == inB.diameter_m && inA.cumulative_percent == inB.cumulative_percent;
    }
  }
};

}  // namespace

bool operator==(const SizeDistribution& inA, const SizeDistribution& inB) noexcept {
  return inA.min_m() == inB.min_m() && inA.max_m() == inB.max_m() &&
         std::visit(SameParameters{}, inA.kind(), inB.kind());
}

}  // namespace rigtwin::model
