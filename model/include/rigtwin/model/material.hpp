#pragma once
// A small catalogue of powder materials with their sources. Values are SI.
#include <span>
#include <string_view>

namespace rigtwin::model {

struct Material {
  std::string_view name;            ///< catalogue key, e.g. "316L"
  double density_kg_m3 = 0.0;
  double youngs_modulus_pa = 0.0;
  double poisson_ratio = 0.0;
  double surface_energy_j_m2 = 0.0;  ///< effective powder surface energy gamma (w = 2 gamma)
  double friction = 0.0;             ///< sliding mu (particle-particle)
  double rolling_friction = 0.0;     ///< mu_r
  double restitution = 0.0;          ///< normal coefficient of restitution
  std::string_view source;          ///< where the numbers come from
  [[nodiscard]] constexpr double shear_modulus_pa() const noexcept {
    return youngs_modulus_pa / (2.0 * (1.0 + poisson_ratio));
  }
};

[[nodiscard]] std::span<const Material> material_catalogue() noexcept;
/// Case-insensitive lookup; throws rigtwin::InputError listing the known names if absent.
[[nodiscard]] const Material& find_material(std::string_view name);

}  // namespace rigtwin::model
