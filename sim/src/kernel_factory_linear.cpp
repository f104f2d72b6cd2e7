// The 24 kernels with the linear_spring_dashpot normal law (kernel_factory.hpp).
#include "kernel_factory.hpp"
#include "rigtwin/sim/contact/linear_spring_dashpot.hpp"

namespace rigtwin::sim::detail {

std::unique_ptr<KernelBase> make_linear(TangentialModel inT, RollingModel inR, AdhesionModel inA, const MaterialTables& inTab) {
  return make_for_normal<contact::LinearSpringDashpot>(inT, inR, inA, inTab);
}

}  // namespace rigtwin::sim::detail
