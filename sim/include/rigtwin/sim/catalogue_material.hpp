#pragma once
// A material of the catalogue (model/material.hpp) as the DEM core's MaterialProps: the one
// record from model to sim, used by a scene's `catalogue = "316L"` and by the twin, so both get
// the same friction, restitution and surface energy (and the DEM default for what the catalogue
// does not give: the EPSD rolling damping).
#include "rigtwin/model/material.hpp"
#include "rigtwin/sim/config.hpp"

namespace rigtwin::sim {

[[nodiscard]] MaterialProps catalogue_material(const model::Material& inMaterial);

}  // namespace rigtwin::sim
