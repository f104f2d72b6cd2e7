// The VTK frames of a run (see vtk_frames.hpp).
#include "vtk_frames.hpp"

#include <cstdio>

namespace rigtwin::sim::detail {

namespace {

std::string frames_file_name(const char* stem, std::int64_t step, const char* ext) {
  char b[64];
  std::snprintf(b, sizeof b, "%s_%09lld.%s", stem, static_cast<long long>(step), ext);
  return b;
}

bool same_place(const ContainerShape& a, const ContainerShape& b) {
  return a.displacement_m.x == b.displacement_m.x && a.displacement_m.y == b.displacement_m.y &&
         a.displacement_m.z == b.displacement_m.z && a.floor_displacement_m.x == b.floor_displacement_m.x &&
         a.floor_displacement_m.y == b.floor_displacement_m.y && a.floor_displacement_m.z == b.floor_displacement_m.z;
}

}  // namespace

Vec3 wall_displacement(const Simulation& sim, std::string_view name) {
  for (const WallState& w : sim.walls()) {
    if (w.spec.name == name) return w.displacement_m;
  }
  return {};
}

VtkFrames::VtkFrames(std::filesystem::path out_dir, const SceneSpec& scene) : mDir(std::move(out_dir)), mScene(scene) {
  if (mScene.output.vtk_format == VtkFormat::xml) {
    mParticlesPvd.emplace(mDir / "particles.pvd");
    mContainerPvd.emplace(mDir / "container.pvd");
  }
}

const char* VtkFrames::ext() const noexcept { return mScene.output.vtk_format == VtkFormat::xml ? "vtp" : "vtk"; }

ContainerShape VtkFrames::shape(const Simulation& sim) const {
  ContainerShape c;
  c.radius_m = 0.5 * mScene.container.diameter_m;
  c.floor_z_m = mScene.container.floor_z_m;
  c.height_m = mScene.container.height_m;
  c.with_lid = mScene.container.lid;
  c.displacement_m = wall_displacement(sim, "side");
  c.floor_displacement_m = wall_displacement(sim, "floor");
  return c;
}

void VtkFrames::write_particles(const Simulation& sim, const std::filesystem::path& file) {
  if (mScene.output.vtk_format == VtkFormat::xml) {
    write_vtp_particles(file, sim.particles(), sim.time_s());
    mParticlesPvd->add(sim.time_s(), file);
  } else {
    write_vtk_particles(file, sim.particles(), sim.time_s());
  }
}

void VtkFrames::add_container(const Simulation& sim) {
  const ContainerShape c = shape(sim);
  // Written where it moved since the last file; else the collection names that file again.
  if (!mLastShape || !same_place(*mLastShape, c)) {
    const std::filesystem::path file = mDir / frames_file_name("container", sim.step_count(), ext());
    if (mScene.output.vtk_format == VtkFormat::xml) write_vtp_container(file, c, sim.time_s());
    else write_vtk_container(file, c);
    mLastShape = c;
    mLastContainer = file;
  }
  if (mContainerPvd) mContainerPvd->add(sim.time_s(), mLastContainer);
}

void VtkFrames::frame(const Simulation& sim) {
  write_particles(sim, mDir / frames_file_name("particles", sim.step_count(), ext()));
  add_container(sim);
}

std::vector<std::filesystem::path> VtkFrames::final(const Simulation& sim) {
  const std::filesystem::path particles = mDir / (std::string("particles_final.") + ext());
  // The final state is its own file and the collections' last entry (replacing a frame written
  // at the same time: PvdCollection::add).
  if (mScene.output.vtk_format == VtkFormat::xml) {
    write_vtp_particles(particles, sim.particles(), sim.time_s());
    mParticlesPvd->add(sim.time_s(), particles);
  } else {
    write_vtk_particles(particles, sim.particles(), sim.time_s());
  }
  const ContainerShape c = shape(sim);
  const std::filesystem::path container = mDir / (std::string("container_final.") + ext());
  if (mScene.output.vtk_format == VtkFormat::xml) {
    write_vtp_container(container, c, sim.time_s());
    mContainerPvd->add(sim.time_s(), container);
  } else {
    write_vtk_container(container, c);
  }
  std::vector<std::filesystem::path> files{particles, container};
  if (mParticlesPvd) {
    files.push_back(mParticlesPvd->path());
    files.push_back(mContainerPvd->path());
  }
  return files;
}

}  // namespace rigtwin::sim::detail
