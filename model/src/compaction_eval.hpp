#pragma once
// Private to model/: the compaction laws' value and analytic gradient on raw parameter arrays
// (no allocation), shared by compaction_law.cpp (public evaluation, extrapolation) and
// compaction_fit.cpp (Levenberg-Marquardt).
#include <cstddef>

#include "rigtwin/model/compaction_law.hpp"

namespace rigtwin::model::detail {

/// rho(t) for theta[0 .. p-1] (natural parameters); when grad != nullptr also d rho / d theta
/// into grad[0 .. p-1].
double compaction_eval(CompactionLaw law, const double* theta, double t, double* grad) noexcept;

}  // namespace rigtwin::model::detail
