#pragma once
// The VTK frames of a run (stage_runner.cpp): particles at every vtk_interval_s and at the end,
// the container at every frame where it has moved since the last one written (a container that
// stands still is written once and named again), in the scene's vtk_format. XML: .vtp files and
// two ParaView collections, particles.pvd and container.pvd, whose timesteps are the simulated
// time (open the .pvd in ParaView: the animation's time axis is the run's). Legacy: .vtk files,
// no collection (kept for tools that read only the old format).
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rigtwin/sim/output.hpp"
#include "rigtwin/sim/scene.hpp"
#include "rigtwin/sim/simulation.hpp"
#include "rigtwin/sim/vtk_xml.hpp"

namespace rigtwin::sim::detail {

/// The rigid displacement of the container wall named `name` ("side", "floor", "lid"); zero for
/// a wall the scene does not have. (The frames' container and the stage runner's measurements.)
[[nodiscard]] Vec3 wall_displacement(const Simulation& sim, std::string_view name);

class VtkFrames {
 public:
  VtkFrames(std::filesystem::path out_dir, const SceneSpec& scene);
  /// A frame at the simulation's current time and step.
  void frame(const Simulation& sim);
  /// particles_final / container_final, and the collections' last entry; returns the files.
  std::vector<std::filesystem::path> final(const Simulation& sim);

 private:
  [[nodiscard]] ContainerShape shape(const Simulation& sim) const;
  void write_particles(const Simulation& sim, const std::filesystem::path& file);
  void add_container(const Simulation& sim);
  [[nodiscard]] const char* ext() const noexcept;

  std::filesystem::path mDir;
  const SceneSpec& mScene;
  std::optional<PvdCollection> mParticlesPvd, mContainerPvd;
  std::optional<ContainerShape> mLastShape;  ///< of the container file last written
  std::filesystem::path mLastContainer;
};

}  // namespace rigtwin::sim::detail
