// `rigtwin density`: packing density from one experiment (seed paper Eq. 8) with its GUM
// standard uncertainty (model/density.hpp). Inputs in lab units (g, mm), checked here so errors
// name the flag and quote the value as typed.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include "cli_util.hpp"
#include "commands.hpp"
#include "rigtwin/model/density.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/material.hpp"

namespace rigtwin::app {

namespace {

struct DensityArgs {
  std::string mass_g;
  std::string particle_density_kg_m3;
  std::string material;
  std::string particle_density_uncertainty_kg_m3 = "0";
  std::string diameter_mm;
  std::string heights_mm;
  std::string balance_resolution_g = "0.01";
  std::string diameter_tolerance_mm = "0.05";
  std::string required_heights = "10";
  bool json = false;
};

std::size_t parse_count(const std::string& text, const char* flag) {
  const double v = require_positive(parse_number(text, flag), flag);
  if (v != std::floor(v) || v > 1e6) throw InputError(flag, "expected a whole number >= 1, got '" + text + "'");
  return static_cast<std::size_t>(v);
}

void run_density(const DensityArgs& a) {
  if (a.mass_g.empty()) throw InputError("--mass-g", "required: the powder mass poured in (g)");
  if (a.diameter_mm.empty()) throw InputError("--diameter-mm", "required: the container's inner diameter (mm)");
  if (a.heights_mm.empty()) throw InputError("--heights-mm", "required: the bed heights round the rim (mm)");

  model::DensityInput in;
  in.powder_mass_kg = require_positive(parse_number(a.mass_g, "--mass-g"), "--mass-g") * 1e-3;
  if (!a.particle_density_kg_m3.empty()) {
    in.particle_density_kg_m3 =
        require_positive(parse_number(a.particle_density_kg_m3, "--particle-density-kg-m3"), "--particle-density-kg-m3");
  } else if (!a.material.empty()) {
    try {
      in.particle_density_kg_m3 = model::find_material(a.material).density_kg_m3;
    } catch (const InputError& e) {
      throw InputError("--material", std::string(e.what()).substr(e.where().size() + 2));
    }
  } else {
    throw InputError("--particle-density-kg-m3", "required (or --material NAME): the particles' material density");
  }
  in.particle_density_uncertainty_kg_m3 = require_non_negative(
      parse_number(a.particle_density_uncertainty_kg_m3, "--particle-density-uncertainty-kg-m3"),
      "--particle-density-uncertainty-kg-m3");
  in.container_diameter_m = require_positive(parse_number(a.diameter_mm, "--diameter-mm"), "--diameter-mm") * 1e-3;
  in.balance_resolution_kg =
      require_non_negative(parse_number(a.balance_resolution_g, "--balance-resolution-g"), "--balance-resolution-g") *
      1e-3;
  in.diameter_tolerance_m =
      require_non_negative(parse_number(a.diameter_tolerance_mm, "--diameter-tolerance-mm"), "--diameter-tolerance-mm") *
      1e-3;
  in.required_heights = parse_count(a.required_heights, "--required-heights");
  const auto heights = parse_number_list(a.heights_mm, "--heights-mm");
  for (std::size_t i = 0; i < heights.size(); ++i) {
    const std::string flag = "--heights-mm[" + std::to_string(i) + "]";
    in.heights_m.push_back(require_positive(heights[i], flag) * 1e-3);
  }
  const std::size_t needed = std::max<std::size_t>(in.required_heights, 2);
  if (heights.size() < needed) {
    throw InputError("--heights-mm", "expected at least " + std::to_string(needed) + " readings, got " +
                                         std::to_string(heights.size()));
  }

  const model::DensityResult r = model::packing_density(in);
  if (r.packing_density > 1.0) {
    spdlog::warn("packing density {:.4f} exceeds 1: check the mass, the particle density and the heights",
                 r.packing_density);
  }
  nlohmann::ordered_json j;
  j["packing_density"] = r.packing_density;
  j["standard_uncertainty"] = r.standard_uncertainty;
  j["expanded_uncertainty_k2"] = 2.0 * r.standard_uncertainty;
  j["bulk_density_kg_m3"] = r.bulk_density_kg_m3;
  j["mean_height_mm"] = r.mean_height_m * 1e3;
  j["height_std_mm"] = r.height_std_m * 1e3;
  j["height_count"] = in.heights_m.size();
  j["container_volume_cm3"] = r.container_volume_m3 * 1e6;
  j["powder_mass_g"] = in.powder_mass_kg * 1e3;
  j["particle_density_kg_m3"] = in.particle_density_kg_m3;
  j["diameter_mm"] = in.container_diameter_m * 1e3;
  j["rel_u_height"] = r.rel_u_height;
  j["rel_u_mass"] = r.rel_u_mass;
  j["rel_u_diameter"] = r.rel_u_diameter;
  j["rel_u_particle_density"] = r.rel_u_particle_density;
  if (a.json) {
    print_json(j);
    return;
  }
  std::cout << fmt::format("packing_density          {:.5f} +- {:.5f} (standard uncertainty, k = 1)\n",
                           r.packing_density, r.standard_uncertainty);
  for (const auto& [key, value] : j.items()) {
    if (key == "packing_density" || key == "standard_uncertainty") continue;
    std::cout << fmt::format("{:<24} {:.10g}\n", key, value.get<double>());
  }
}

}  // namespace

void add_density_command(CLI::App& root) {
  auto a = std::make_shared<DensityArgs>();
  CLI::App* cmd = root.add_subcommand("density", "packing density of one experiment (Eq. 8) with its uncertainty");
  cmd->add_option("--mass-g", a->mass_g, "powder mass m_p (g)");
  cmd->add_option("--particle-density-kg-m3", a->particle_density_kg_m3, "particle material density rho_p (kg/m^3)");
  cmd->add_option("--material", a->material, "take rho_p from the material catalogue (e.g. 316L, iron)");
  cmd->add_option("--particle-density-uncertainty-kg-m3", a->particle_density_uncertainty_kg_m3,
                  "standard uncertainty of rho_p (kg/m^3)")
      ->capture_default_str();
  cmd->add_option("--diameter-mm", a->diameter_mm, "container inner diameter D (mm)");
  cmd->add_option("--heights-mm", a->heights_mm, "bed heights round the rim, comma-separated (mm)");
  cmd->add_option("--balance-resolution-g", a->balance_resolution_g, "balance resolution (g)")->capture_default_str();
  cmd->add_option("--diameter-tolerance-mm", a->diameter_tolerance_mm, "+- tolerance of D (mm)")
      ->capture_default_str();
  cmd->add_option("--required-heights", a->required_heights, "readings the rig's protocol asks for")
      ->capture_default_str();
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([a] { run_density(*a); });
}

}  // namespace rigtwin::app
