// See run_record.hpp.
#include "run_record.hpp"

#include <nlohmann/json.hpp>
#include <vector>

namespace rigtwin::twin::detail {
namespace {

namespace fs = std::filesystem;

nlohmann::json physics_json(const sim::RunReport& rep, const std::vector<std::string>& notes,
                            const std::vector<std::string>& limitations) {
  nlohmann::json terms = nlohmann::json::array();
  for (const auto& t : rep.physics)
    terms.push_back({{"term", t.name}, {"model", t.model}, {"active", t.active}, {"reason", t.reason}});
  return {{"terms", terms}, {"dt_reason", rep.dt_reason}, {"notes", notes}, {"limitations", limitations},
          {"stages", [&] {
             nlohmann::json s = nlohmann::json::array();
             for (const auto& st : rep.stages)
               s.push_back({{"name", st.name}, {"kind", st.kind}, {"steps", st.steps}, {"end_time_s", st.end_time_s},
                            {"stop_reason", st.stop_reason}});
             return s;
           }()}};
}

void add_measurement_results(const sim::Measurements& m, std::vector<db::SimulationResult>& out) {
  static const char* cNames[] = {"packing_density_a", "packing_density_b", "packing_density_c"};
  for (std::size_t i = 0; i < 3; ++i) {
    const bool ok = i < m.slabs.size() && i < m.slab_below_surface.size() && m.slab_below_surface[i];
    out.push_back({cNames[i], ok ? m.slabs[i].packing_fraction : cNaN, ""});
    if (i < m.slabs.size()) {
      out.push_back({std::string("position_") + "abc"[i] + "_height_m", m.slabs[i].spec.centre_above_floor_m, "m"});
    }
  }
  out.push_back({"packing_density_bulk_eq8", m.bulk ? m.bulk->packing_density : cNaN, ""});
  out.push_back({"packing_density_bulk_eq8_u", m.bulk ? m.bulk->standard_uncertainty : cNaN, ""});
  out.push_back({"bed_height_m", m.bulk ? m.bulk->mean_height_m : cNaN, "m"});
  out.push_back({"packing_fraction_peer", m.peer ? m.peer->packing_fraction : cNaN, ""});
  out.push_back({"coordination_number", m.coordination_number, ""});
}

void add_run_results(const sim::RunReport& rep, std::vector<db::SimulationResult>& out) {
  out.push_back({"simulated_time_s", rep.simulated_time_s, "s"});
  out.push_back({"steps", static_cast<double>(rep.steps), ""});
  out.push_back({"kinetic_energy_j", rep.kinetic_energy_j, "J"});
  out.push_back({"max_overlap_over_radius", rep.max_overlap_over_radius, ""});
  out.push_back({"peak_overlap_over_radius", rep.peak_overlap_over_radius, ""});
  out.push_back({"particles_lost", static_cast<double>(rep.particles_lost), ""});
}

void add_bed_results(const TwinBed& b, std::vector<db::SimulationResult>& out) {
  out.push_back({"scale", b.scale, ""});
  out.push_back({"twin_diameter_m", b.diameter_m, "m"});
  out.push_back({"twin_fill_height_m", b.fill_height_m, "m"});
  out.push_back({"youngs_modulus_pa", b.youngs_modulus_pa, "Pa"});
  out.push_back({"surface_energy_j_m2", b.surface_energy_j_m2, "J/m2"});
}

}  // namespace

std::string relative_path(const fs::path& p, const fs::path& base) { return fs::relative(p, base).generic_string(); }

db::SimulationRecord run_record(db::SimulationKind kind, const std::string& hash, const std::string& text,
                                const TwinContext& ctx, const TwinOptions& o, const sim::RunReport& rep,
                                const TwinBed& bed, const fs::path& out_dir) {
  db::SimulationRecord r;
  r.kind = kind;
  r.content_hash = hash;
  r.scene_text = text;
  r.code_version = ctx.code_version;
  r.seed = static_cast<std::int64_t>(o.seed);
  r.threads = rep.threads;
  r.dt_s = rep.dt_s;
  r.wall_s = rep.wall_time_s;
  r.physics_json = physics_json(rep, bed.notes, twin_limitations(bed, o.drive)).dump();
  r.particle_count = static_cast<std::int64_t>(rep.particles);
  r.output_dir = relative_path(out_dir, ctx.base_dir);
  add_measurement_results(rep.measurements, r.results);
  add_run_results(rep, r.results);
  add_bed_results(bed, r.results);
  return r;
}


}  // namespace rigtwin::twin::detail
