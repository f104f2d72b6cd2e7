// The material catalogue. Every row says where its numbers come from; where a number is an
// assumption (no measurement for that powder), the source says so.
#include "rigtwin/model/material.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <string>

#include "rigtwin/model/error.hpp"

namespace rigtwin::model {

namespace {

// The seed paper (Section 4.1) writes "rolling and sliding friction coefficients were 0.3 and
// 0.015, respectively"; read literally that is a rolling coefficient 20x the sliding one, which
// no granular material shows, so we take it reversed: sliding mu = 0.3, rolling mu_r = 0.015
// (reference-physics.md, "Rolling friction").
constexpr double cPaperSliding = 0.3;
constexpr double cPaperRolling = 0.015;
// The paper gives a damping ratio zeta = 0.2 and no restitution; for a linear spring-dashpot
// e = exp(-pi zeta / sqrt(1 - zeta^2)) = 0.527.
constexpr double cPaperRestitution = 0.527;
// Effective surface energy of AM metal powder, measured for Ti-6Al-4V (Meier et al., Powder
// Technol. 343, 855, 2019): far below flat-metal values (30-50 mJ/m^2).
constexpr double cMetalPowderSurfaceEnergy = 0.1e-3;

constexpr std::array<Material, 6> cCatalogue{{
    {"316L", 7980.0, 193e9, 0.30, cMetalPowderSurfaceEnergy, cPaperSliding, cPaperRolling,
     cPaperRestitution,
     "density 7.98 g/cm^3: seed paper Sec. 4.1; Y 193 GPa, nu 0.3: AISI 316L handbook values "
     "(reference-physics.md); mu 0.3, mu_r 0.015, e from damping ratio 0.2: seed paper Sec. 4.1 "
     "(friction read reversed); gamma 0.1 mJ/m^2 assumed from Meier et al. 2019 (Ti-6Al-4V)"},
    {"iron", 7870.0, 211e9, 0.29, cMetalPowderSurfaceEnergy, cPaperSliding, cPaperRolling,
     cPaperRestitution,
     "pure iron: density 7.87 g/cm^3, Y 211 GPa, nu 0.29 (CRC Handbook of Chemistry and Physics / "
     "ASM Handbook Vol. 2); the seed paper's experimental powder (Sec. 2.2); friction and e as "
     "the paper's 316L DEM set; gamma assumed from Meier et al. 2019"},
    {"Ti-6Al-4V", 4430.0, 114e9, 0.34, 0.1e-3, cPaperSliding, cPaperRolling, cPaperRestitution,
     "density 4.43 g/cm^3, Y 114 GPa, nu 0.34: ASM Handbook (Ti-6Al-4V, annealed); gamma 0.1 "
     "mJ/m^2 measured for AM powder: Meier et al., Powder Technol. 343, 855 (2019); friction and e "
     "assumed as the seed paper's set"},
    {"17-4PH", 7800.0, 197e9, 0.27, cMetalPowderSurfaceEnergy, cPaperSliding, cPaperRolling,
     cPaperRestitution,
     "17-4PH: density ~7.8 g/cm^3, Y ~197 GPa (28.5e6 psi), nu 0.27: typical producer data-sheet "
     "values (e.g. AK Steel 17-4 PH bulletin); friction, e and gamma assumed as for 316L"},
    {"AlSi10Mg", 2670.0, 70e9, 0.33, cMetalPowderSurfaceEnergy, cPaperSliding, cPaperRolling,
     cPaperRestitution,
     "AlSi10Mg: density 2.67 g/cm^3, Y 70 GPa, nu 0.33: typical cast-alloy values (EN AC-43000, "
     "AM powder data sheets); friction, e and gamma assumed as for 316L"},
    {"glass", 2500.0, 70e9, 0.22, 0.0, 0.092, cPaperRolling, 0.97,
     "soda-lime glass beads: density 2.5 g/cm^3, Y 70 GPa, nu 0.22 (handbook); mu 0.092 and "
     "e 0.97 measured for glass spheres: Foerster et al., Phys. Fluids 6, 1108 (1994); mu_r "
     "assumed; no adhesion (dry beads well above 100 um)"},
}};

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

}  // namespace

std::span<const Material> material_catalogue() noexcept { return cCatalogue; }

const Material& find_material(std::string_view name) {
  for (const Material& m : cCatalogue) {
    if (iequals(m.name, name)) return m;
  }
  std::string known;
  for (const Material& m : cCatalogue) {
    if (!known.empty()) known += ", ";
    known += m.name;
  }
  throw InputError("material", "unknown material '" + std::string(name) + "', expected one of: " + known);
}

}  // namespace rigtwin::model
