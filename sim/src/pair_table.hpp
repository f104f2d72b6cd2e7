#pragma once
// Mixed pair materials (private): from two MaterialProps, the named mixing rules and the model
// choice to the PairMaterial every contact law builds its parameters from.
#include "rigtwin/sim/config.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::detail {

/// @param inRefMeff_kg, inRefReff_m  the pair used to solve A_n from e (hertz_brilliantov only).
[[nodiscard]] contact::PairMaterial make_pair_material(const MaterialProps& inA, const MaterialProps& inB,
                                                       const MixingRules& inMix, const ContactModelChoice& inModel,
                                                       double inRefMeff_kg, double inRefReff_m);

}  // namespace rigtwin::sim::detail
