// The 24 kernels with the hertz_mindlin_restitution normal law (kernel_factory.hpp).
#include "kernel_factory.hpp"
#include "rigtwin/sim/contact/hertz_mindlin_restitution.hpp"

namespace rigtwin::sim::detail {

std::unique_ptr<KernelBase> make_hertz_mindlin(TangentialModel inT, RollingModel inR, AdhesionModel inA, const MaterialTables& inTab) {
  return make_for_normal<contact::HertzMindlinRestitution>(inT, inR, inA, inTab);
}

}  // namespace rigtwin::sim::detail
