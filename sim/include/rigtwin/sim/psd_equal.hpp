#pragma once
// Equality of size distributions, so that scene specs (ParticlesSpec holds one) can compare with
// a defaulted operator== (issue 13: parse_scene(write_scene(s)) == s). model::SizeDistribution
// has none of its own; this one lives in sim/ until model/psd.hpp gets a defaulted one, and is
// declared in namespace model so that argument-dependent lookup finds it (std::optional's ==
// included). Two distributions are equal when they are the same kind with the same parameters
// and the same truncation range [min_m, max_m] (the CDF values at the ends follow from these).
#include "rigtwin/model/psd.hpp"

namespace rigtwin::model {

[[nodiscard]] bool operator==(const SizeDistribution& inA, const SizeDistribution& inB) noexcept;

}  // namespace rigtwin::model
