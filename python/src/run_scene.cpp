// rigtwin.run_scene(scene, ...): a scene run by the embedded DEM core (sim::run_scene, as
// `rigtwin sim run` runs it), returning the final particles as numpy arrays. The GIL is released
// while the engine runs (its OpenMP threads never touch Python), so other Python threads go on;
// it is taken back briefly at each stage check, so Ctrl-C stops a long run.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <optional>
#include <string>

#include "convert.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/build.hpp"
#include "rigtwin/sim/scene.hpp"

namespace rigtwin::python {

namespace {

namespace fs = std::filesystem;

// The final state, copied out of the engine on its own thread (RunOptions::on_finish) while the
// GIL is released: plain vectors here, numpy arrays once the GIL is back.
struct FinalParticles {
  std::vector<double> position_m, velocity_m_s, angular_velocity_rad_s;  // N x 3, row-major
  std::vector<double> radius_m, mass_kg;
  std::vector<std::int64_t> id;
  std::vector<std::uint32_t> type;
};

void copy_vec3(std::span<const sim::Vec3> from, std::vector<double>& to) {
  to.resize(3 * from.size());
  for (std::size_t i = 0; i < from.size(); ++i) {
    to[3 * i] = from[i].x;
    to[3 * i + 1] = from[i].y;
    to[3 * i + 2] = from[i].z;
  }
}

FinalParticles copy_final(const sim::ParticleStore& p) {
  FinalParticles f;
  copy_vec3(p.positions(), f.position_m);
  copy_vec3(p.velocities(), f.velocity_m_s);
  copy_vec3(p.angular_velocities(), f.angular_velocity_rad_s);
  f.radius_m.assign(p.radii().begin(), p.radii().end());
  f.mass_kg.assign(p.masses().begin(), p.masses().end());
  f.id.assign(p.ids().begin(), p.ids().end());
  f.type.assign(p.types().begin(), p.types().end());
  return f;
}

py::array_t<double> n_by_3(const std::vector<double>& rows) {
  py::array_t<double> a({static_cast<py::ssize_t>(rows.size() / 3), py::ssize_t{3}});
  std::copy(rows.begin(), rows.end(), a.mutable_data());
  return a;
}

// A str holding a newline is TOML text; anything else (str or os.PathLike) names a scene file.
sim::SceneSpec load(const py::object& scene, const std::optional<fs::path>& base_dir) {
  if (py::isinstance<py::str>(scene)) {
    const std::string text = scene.cast<std::string>();
    if (text.find('\n') != std::string::npos)
      return sim::parse_scene(text, "<scene text>", base_dir ? *base_dir : fs::current_path());
  }
  const fs::path path = scene.cast<fs::path>();
  if (base_dir) throw InputError("base_dir", "only for scene text; a scene file's paths resolve against its folder");
  return sim::load_scene(path);
}

py::dict summary(const sim::RunReport& r) {
  py::dict d;
  d["scene"] = r.scene_name;
  d["particles"] = r.particles;
  d["steps"] = r.steps;
  d["simulated_time_s"] = r.simulated_time_s;
  d["wall_time_s"] = r.wall_time_s;
  d["dt_s"] = r.dt_s;
  d["dt_reason"] = r.dt_reason;
  d["threads"] = r.threads;
  d["kinetic_energy_j"] = r.kinetic_energy_j;
  d["max_overlap_over_radius"] = r.max_overlap_over_radius;
  d["peak_overlap_over_radius"] = r.peak_overlap_over_radius;
  d["particles_lost"] = r.particles_lost;
  d["surface_z_m"] = r.measurements.surface_z_m;
  d["coordination_number"] = r.measurements.coordination_number;
  d["packing_density_bulk_eq8"] =
      r.measurements.bulk ? py::cast(r.measurements.bulk->packing_density) : py::object(py::none());
  py::list files;
  for (const auto& f : r.files) files.append(f.string());
  d["files"] = files;
  return d;
}

py::dict run(const py::object& scene, int threads, const std::optional<fs::path>& out_dir,
             const std::optional<fs::path>& base_dir) {
  if (threads < 0 || threads > 1024) throw InputError("threads", "expected 0 (the scene's) or 1..1024, got " + std::to_string(threads));
  const sim::SceneSpec spec = load(scene, base_dir);
  sim::RunOptions opts;
  opts.threads = threads;
  if (out_dir) opts.out_dir = *out_dir;
  FinalParticles final_state;
  opts.on_finish = [&final_state](const sim::Simulation& s) { final_state = copy_final(s.particles()); };
  // Ctrl-C (or any Python signal handler that raises) ends a long run at its next stage check:
  // the GIL is taken for a moment to run the handlers, and the exception they raise ends
  // run_scene (an exception from on_check ends the run, build.hpp) and reaches the caller.
  opts.on_check = [](const sim::Simulation&, const sim::StageCheck&) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  };
  sim::RunReport report;
  {
    py::gil_scoped_release release;
    report = sim::run_scene(spec, opts);
  }
  py::dict d;
  d["positions_m"] = n_by_3(final_state.position_m);
  d["velocities_m_s"] = n_by_3(final_state.velocity_m_s);
  d["angular_velocities_rad_s"] = n_by_3(final_state.angular_velocity_rad_s);
  d["radii_m"] = to_numpy(final_state.radius_m);
  d["masses_kg"] = to_numpy(final_state.mass_kg);
  d["ids"] = to_numpy(final_state.id);
  d["types"] = to_numpy(final_state.type);
  d["container_diameter_m"] = spec.container.diameter_m;
  d["container_height_m"] = spec.container.height_m;
  d["container_floor_z_m"] = spec.container.floor_z_m;
  d["report"] = summary(report);
  return d;
}

}  // namespace

void bind_run_scene(py::module_& m) {
  m.def("run_scene", &run, py::arg("scene"), py::kw_only(), py::arg("threads") = 0, py::arg("out_dir") = py::none(),
        py::arg("base_dir") = py::none(), R"doc(
Runs a scene (docs/scenes.md) with the embedded DEM core, as `rigtwin sim run` does, and returns
the final particles: positions_m, velocities_m_s, angular_velocities_rad_s (N x 3 numpy arrays),
radii_m, masses_kg, ids, types (length N), the container (container_diameter_m,
container_height_m, container_floor_z_m) and report (the run's summary: steps, dt_s,
kinetic_energy_j, particles_lost, ...).

scene: a path (str or os.PathLike) of a scene file, or the TOML text itself (a str holding a
newline; its relative paths resolve against base_dir, default the current folder).
threads: OpenMP threads (0: the scene's engine.threads). out_dir: where to write the scene's
outputs (series.csv, VTK, dump, checkpoints); None: no files. The GIL is released while the
engine runs; Ctrl-C (KeyboardInterrupt) ends it at the next stage check. A bad scene raises rigtwin.InputError (a ValueError) naming file:line and the key;
an unstable run raises rigtwin.InstabilityError.)doc");
}

}  // namespace rigtwin::python
