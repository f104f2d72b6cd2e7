// The one place where the scene's contact-model choice becomes a compiled kernel.
#include "kernel_factory.hpp"

namespace rigtwin::sim::detail {

std::unique_ptr<KernelBase> make_kernel(NormalModel inNormal, TangentialModel inTangential, RollingModel inRolling,
                                        AdhesionModel inAdhesion, const MaterialTables& inTables) {
  switch (inNormal) {
    case NormalModel::hertz_brilliantov: return make_hertz_brilliantov(inTangential, inRolling, inAdhesion, inTables);
    case NormalModel::linear_spring_dashpot: return make_linear(inTangential, inRolling, inAdhesion, inTables);
    case NormalModel::hertz_mindlin_restitution: break;
  }
  return make_hertz_mindlin(inTangential, inRolling, inAdhesion, inTables);
}

}  // namespace rigtwin::sim::detail
