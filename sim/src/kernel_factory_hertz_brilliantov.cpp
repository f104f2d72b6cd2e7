// The 24 kernels with the hertz_brilliantov normal law (kernel_factory.hpp).
#include "kernel_factory.hpp"
#include "rigtwin/sim/contact/hertz_brilliantov.hpp"

namespace rigtwin::sim::detail {

std::unique_ptr<KernelBase> make_hertz_brilliantov(TangentialModel inT, RollingModel inR, AdhesionModel inA, const MaterialTables& inTab) {
  return make_for_normal<contact::HertzBrilliantov>(inT, inR, inA, inTab);
}

}  // namespace rigtwin::sim::detail
