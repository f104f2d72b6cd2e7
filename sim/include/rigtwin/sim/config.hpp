#pragma once
// The engine configuration a scene maps to. Everything SI; field names carry units.
// A scene file (owned by sim/scene.*) fills this; the engine validates it on construction.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rigtwin/sim/motion.hpp"
#include "rigtwin/sim/vec3.hpp"

namespace rigtwin::sim {

/// Gravity of every scene unless it names its own (m/s^2): 9.81, as the peers' input scripts
/// (LIGGGHTS, LAMMPS; docs/scenes.md) use it. The rig model's Gamma = A w^2 / g takes standard
/// gravity, 9.80665 (model/kinematics.hpp): the two differ by 0.035 %.
inline constexpr double cDefaultGravity_m_s2 = 9.81;

/// One material (a particle type or a wall).
struct MaterialProps {
  std::string name;
  double youngs_modulus_pa = 0.0;
  double poisson_ratio = 0.3;
  double density_kg_m3 = 0.0;         ///< informative for walls; particles carry their own mass
  double restitution = 0.5;           ///< normal coefficient of restitution e
  double friction = 0.0;              ///< sliding mu
  double rolling_friction = 0.0;      ///< mu_r
  double surface_energy_j_m2 = 0.0;   ///< gamma; work of adhesion of a like pair w = 2 gamma
  double rolling_damping = 0.3;       ///< EPSD viscous damping ratio eta_r (Ai et al. 2011)
  friend bool operator==(const MaterialProps&, const MaterialProps&) = default;
};

/// Named mixing rules for the pair values that are not fixed by contact mechanics (Y*, G* always
/// follow the Hertz/Mindlin combination of reference-physics.md).
enum class MixingRule { geometric, arithmetic, harmonic, min, max };
[[nodiscard]] std::string_view to_string(MixingRule inRule) noexcept;
/// Throws rigtwin::InputError(inWhere, ...) listing the known names.
[[nodiscard]] MixingRule parse_mixing_rule(std::string_view inName, const std::string& inWhere);
[[nodiscard]] double mix(MixingRule inRule, double inA, double inB) noexcept;

struct MixingRules {
  MixingRule restitution = MixingRule::geometric;
  MixingRule friction = MixingRule::geometric;
  MixingRule rolling_friction = MixingRule::geometric;
  /// Work of adhesion of an unlike pair: w = 2 mix(gamma_i, gamma_j) (geometric: Berthelot).
  MixingRule surface_energy = MixingRule::geometric;
  MixingRule rolling_damping = MixingRule::arithmetic;
  friend bool operator==(const MixingRules&, const MixingRules&) = default;
};

enum class NormalModel {
  hertz_brilliantov,          ///< Eq. 11-12, A_n from e at reference_speed_m_s
  hertz_mindlin_restitution,  ///< LIGGGHTS/EDEM speed-independent e (peers/README)
  linear_spring_dashpot,      ///< k_n in N/m, c from e (paper Table 1 stiffness axis)
};
enum class TangentialModel { none, mindlin_history };
enum class RollingModel { none, cdt, epsd };
enum class AdhesionModel { none, jkr, vdw, jkr_vdw, automatic };

[[nodiscard]] std::string_view to_string(NormalModel) noexcept;
[[nodiscard]] std::string_view to_string(TangentialModel) noexcept;
[[nodiscard]] std::string_view to_string(RollingModel) noexcept;
[[nodiscard]] std::string_view to_string(AdhesionModel) noexcept;
/// Parsers accept the to_string names ("auto" for automatic); throw rigtwin::InputError.
[[nodiscard]] NormalModel parse_normal_model(std::string_view, const std::string& inWhere);
[[nodiscard]] TangentialModel parse_tangential_model(std::string_view, const std::string& inWhere);
[[nodiscard]] RollingModel parse_rolling_model(std::string_view, const std::string& inWhere);
[[nodiscard]] AdhesionModel parse_adhesion_model(std::string_view, const std::string& inWhere);

struct ContactModelChoice {
  NormalModel normal = NormalModel::hertz_mindlin_restitution;
  TangentialModel tangential = TangentialModel::mindlin_history;
  RollingModel rolling = RollingModel::cdt;
  AdhesionModel adhesion = AdhesionModel::none;
  /// hertz_brilliantov: impact speed at which the material restitution e holds (m/s).
  double reference_speed_m_s = 1.0;
  /// linear_spring_dashpot: normal stiffness (N/m).
  double linear_stiffness_n_m = 0.0;
  /// hertz_mindlin_restitution: clamp F_n >= 0 (LIGGGHTS limitForce on). Off by default to match
  /// the peer inputs (limitForce off). hertz_brilliantov is always clamped (Eq. 11).
  bool clamp_normal_force = false;
  /// van der Waals (Eq. 14): minimum separation and cut-off gap (m).
  double vdw_min_separation_m = 0.165e-9;
  double vdw_cutoff_m = 1.0e-6;
  /// automatic adhesion: skip adhesion when the Bond number F_adh,max / (m g) of the smallest
  /// particle is below this.
  double auto_bond_threshold = 0.01;
  friend bool operator==(const ContactModelChoice&, const ContactModelChoice&) = default;
};

/// A wall. Planes: `point` on the plane and unit `normal` pointing into the particle side.
/// Cylinder: inner side wall of a vertical (z) cylinder through `point` with `radius_m`,
/// particles inside. A moving wall follows ContainerMotion.
struct WallSpec {
  enum class Kind { plane, cylinder_inner };
  Kind kind = Kind::plane;
  std::string name;
  Vec3 point{};
  Vec3 normal{0.0, 0.0, 1.0};
  double radius_m = 0.0;
  std::uint32_t material = 0;   ///< index into EngineConfig::wall_materials
  bool moves = true;            ///< follows the container motion
};

struct TimeStepChoice {
  /// > 0: use this step (s). 0: automatic = min(rayleigh_fraction * t_R, t_H / hertz_steps)
  /// (t_R of the smallest particle, t_H the Hertz contact time at hertz_speed_m_s); the
  /// engine logs which limit won and why.
  double fixed_s = 0.0;
  double rayleigh_fraction = 0.2;
  double hertz_steps = 30.0;
  double hertz_speed_m_s = 1.0;
  friend bool operator==(const TimeStepChoice&, const TimeStepChoice&) = default;
};

struct StabilityLimits {
  double max_overlap_ratio = 0.2;    ///< overlap / smaller radius beyond which the run stops
  int check_every_steps = 50;        ///< kinetic energy / NaN check interval
  double energy_factor = 100.0;      ///< runaway: KE > factor * energy budget
  friend bool operator==(const StabilityLimits&, const StabilityLimits&) = default;
};

struct EngineConfig {
  std::vector<MaterialProps> materials;       ///< per particle type
  std::vector<MaterialProps> wall_materials;  ///< per wall material index
  MixingRules mixing{};
  ContactModelChoice model{};
  std::vector<WallSpec> walls;
  ContainerMotion motion{};
  Vec3 gravity_m_s2{0.0, 0.0, -cDefaultGravity_m_s2};
  TimeStepChoice dt{};
  /// Verlet skin (m); <= 0: 0.2 * the smallest diameter (the peers'
  /// 0.2 d). The list is rebuilt when any particle (or moving wall) has moved skin/2.
  double skin_m = 0.0;
  int threads = 1;                 ///< OpenMP threads; results are bitwise independent of it
  int reorder_every_steps = 2000;  ///< spatial re-sort interval (fixed in steps: restarts repeat it)
  StabilityLimits stability{};
};

/// Convenience: the peer container, a vertical cylinder of radius R on the z axis with a floor at
/// floor_z (normal +z) and an optional lid (normal -z). Walls are named "side", "floor", "lid".
void add_cylinder_container(EngineConfig& ioConfig, double inRadius_m, double inFloorZ_m,
                            std::optional<double> inLidZ_m, std::uint32_t inMaterial = 0);

}  // namespace rigtwin::sim
