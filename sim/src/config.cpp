// Names, parsers and mixing rules of the engine configuration (config.hpp).
#include <array>
#include <cmath>
#include <string>

#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/config.hpp"

namespace rigtwin::sim {
namespace {

template <class E, std::size_t K>
E parse_enum(std::string_view inName, const std::string& inWhere, const std::array<std::pair<std::string_view, E>, K>& inTable) {
  std::string known;
  for (const auto& [name, value] : inTable) {
    if (name == inName) return value;
    known += (known.empty() ? "" : ", ") + std::string(name);
  }
  throw InputError(inWhere, "unknown value '" + std::string(inName) + "', expected one of: " + known);
}

constexpr std::array<std::pair<std::string_view, MixingRule>, 5> cMixing{{{"geometric", MixingRule::geometric},
    {"arithmetic", MixingRule::arithmetic}, {"harmonic", MixingRule::harmonic}, {"min", MixingRule::min},
    {"max", MixingRule::max}}};
constexpr std::array<std::pair<std::string_view, NormalModel>, 3> cNormal{{{"hertz_brilliantov", NormalModel::hertz_brilliantov},
    {"hertz_mindlin_restitution", NormalModel::hertz_mindlin_restitution},
    {"linear_spring_dashpot", NormalModel::linear_spring_dashpot}}};
constexpr std::array<std::pair<std::string_view, TangentialModel>, 2> cTangential{{{"none", TangentialModel::none},
    {"mindlin_history", TangentialModel::mindlin_history}}};
constexpr std::array<std::pair<std::string_view, RollingModel>, 3> cRolling{{{"none", RollingModel::none},
    {"cdt", RollingModel::cdt}, {"epsd", RollingModel::epsd}}};
constexpr std::array<std::pair<std::string_view, AdhesionModel>, 5> cAdhesion{{{"none", AdhesionModel::none},
    {"jkr", AdhesionModel::jkr}, {"vdw", AdhesionModel::vdw}, {"jkr_vdw", AdhesionModel::jkr_vdw},
    {"auto", AdhesionModel::automatic}}};

template <class E, std::size_t K>
std::string_view name_of(E inValue, const std::array<std::pair<std::string_view, E>, K>& inTable) noexcept {
  for (const auto& [name, value] : inTable) {
    if (value == inValue) return name;
  }
  return "?";
}

}  // namespace

std::string_view to_string(MixingRule inRule) noexcept { return name_of(inRule, cMixing); }
std::string_view to_string(NormalModel inM) noexcept { return name_of(inM, cNormal); }
std::string_view to_string(TangentialModel inM) noexcept { return name_of(inM, cTangential); }
std::string_view to_string(RollingModel inM) noexcept { return name_of(inM, cRolling); }
std::string_view to_string(AdhesionModel inM) noexcept { return name_of(inM, cAdhesion); }

MixingRule parse_mixing_rule(std::string_view inName, const std::string& inWhere) { return parse_enum(inName, inWhere, cMixing); }
NormalModel parse_normal_model(std::string_view inName, const std::string& inWhere) { return parse_enum(inName, inWhere, cNormal); }
TangentialModel parse_tangential_model(std::string_view inName, const std::string& inWhere) {
  return parse_enum(inName, inWhere, cTangential);
}
RollingModel parse_rolling_model(std::string_view inName, const std::string& inWhere) { return parse_enum(inName, inWhere, cRolling); }
AdhesionModel parse_adhesion_model(std::string_view inName, const std::string& inWhere) {
  return parse_enum(inName, inWhere, cAdhesion);
}

double mix(MixingRule inRule, double inA, double inB) noexcept {
  switch (inRule) {
    case MixingRule::geometric: return std::sqrt(inA * inB);
    case MixingRule::arithmetic: return 0.5 * (inA + inB);
    case MixingRule::harmonic: return (inA + inB) > 0.0 ? 2.0 * inA * inB / (inA + inB) : 0.0;
    case MixingRule::min: return std::fmin(inA, inB);
    case MixingRule::max: return std::fmax(inA, inB);
  }
  return inA;
}

void add_cylinder_container(EngineConfig& ioConfig, double inRadius_m, double inFloorZ_m,
                            std::optional<double> inLidZ_m, std::uint32_t inMaterial) {
  WallSpec side;
  side.kind = WallSpec::Kind::cylinder_inner;
  side.name = "side";
  side.point = {0.0, 0.0, inFloorZ_m};
  side.radius_m = inRadius_m;
  side.material = inMaterial;
  ioConfig.walls.push_back(side);
  WallSpec floor;
  floor.name = "floor";
  floor.point = {0.0, 0.0, inFloorZ_m};
  floor.normal = {0.0, 0.0, 1.0};
  floor.material = inMaterial;
  ioConfig.walls.push_back(floor);
  if (inLidZ_m) {
    WallSpec lid;
    lid.name = "lid";
    lid.point = {0.0, 0.0, *inLidZ_m};
    lid.normal = {0.0, 0.0, -1.0};
    lid.material = inMaterial;
    ioConfig.walls.push_back(lid);
  }
}

}  // namespace rigtwin::sim
