#pragma once
// Maps the run-time model choice to one compiled PairKernel (private). Split by normal law into
// three translation units (kernel_factory_*.cpp) to keep each compile small.
#include <memory>

#include "kernel.hpp"
#include "pair_kernel.hpp"
#include "rigtwin/sim/contact/adhesion_jkr.hpp"
#include "rigtwin/sim/contact/adhesion_vdw.hpp"
#include "rigtwin/sim/contact/mindlin_tangential.hpp"
#include "rigtwin/sim/contact/no_term.hpp"
#include "rigtwin/sim/contact/rolling_cdt.hpp"
#include "rigtwin/sim/contact/rolling_epsd.hpp"

namespace rigtwin::sim::detail {

template <class N, class T, class R>
std::unique_ptr<KernelBase> make_with_adhesion(AdhesionModel inA, const MaterialTables& inT) {
  switch (inA) {
    case AdhesionModel::jkr: return std::make_unique<PairKernel<contact::ComposedLaw<N, T, R, contact::JkrAdhesion>>>(inT);
    case AdhesionModel::vdw: return std::make_unique<PairKernel<contact::ComposedLaw<N, T, R, contact::VdwAdhesion>>>(inT);
    case AdhesionModel::jkr_vdw: return std::make_unique<PairKernel<contact::ComposedLaw<N, T, R, contact::JkrVdwAdhesion>>>(inT);
    default: return std::make_unique<PairKernel<contact::ComposedLaw<N, T, R, contact::NoAdhesion>>>(inT);
  }
}

template <class N, class T>
std::unique_ptr<KernelBase> make_with_rolling(RollingModel inR, AdhesionModel inA, const MaterialTables& inT) {
  switch (inR) {
    case RollingModel::cdt: return make_with_adhesion<N, T, contact::RollingCdt>(inA, inT);
    case RollingModel::epsd: return make_with_adhesion<N, T, contact::RollingEpsd>(inA, inT);
    default: return make_with_adhesion<N, T, contact::NoRolling>(inA, inT);
  }
}

template <class N>
std::unique_ptr<KernelBase> make_for_normal(TangentialModel inT, RollingModel inR, AdhesionModel inA, const MaterialTables& inTab) {
  if (inT == TangentialModel::mindlin_history) return make_with_rolling<N, contact::MindlinTangential>(inR, inA, inTab);
  return make_with_rolling<N, contact::NoTangential>(inR, inA, inTab);
}

std::unique_ptr<KernelBase> make_hertz_brilliantov(TangentialModel, RollingModel, AdhesionModel, const MaterialTables&);
std::unique_ptr<KernelBase> make_hertz_mindlin(TangentialModel, RollingModel, AdhesionModel, const MaterialTables&);
std::unique_ptr<KernelBase> make_linear(TangentialModel, RollingModel, AdhesionModel, const MaterialTables&);

}  // namespace rigtwin::sim::detail
