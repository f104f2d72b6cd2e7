#pragma once
// VTK XML output for ParaView (issue 19): PolyData files (.vtp, appended raw binary, little
// endian, UInt64 block headers; VTK file formats, "XML File Formats", kitware.com) and the
// ParaView collection (.pvd) that gives a series of them a time axis. Particles carry the same
// point data as the legacy writer (output.hpp): radius (m), velocity (m/s), angular_velocity
// (rad/s), id, type; every file also holds its simulated time as the field TimeValue (s), which
// ParaView and VisIt show. The container is the same mesh as the legacy container_final.vtk.
#include <filesystem>
#include <string>
#include <vector>

#include "rigtwin/sim/output.hpp"
#include "rigtwin/sim/particles.hpp"

namespace rigtwin::sim {

/// Particles as one vertex each. Throws InputError(path, ...) when the file cannot be written;
/// written atomically (a temporary file renamed), so a killed run leaves no half file.
void write_vtp_particles(const std::filesystem::path& path, const ParticleStore& particles, double time_s);

/// The container (side quads, floor polygon, the lid when it has one) at its displacement.
void write_vtp_container(const std::filesystem::path& path, const ContainerShape& shape, double time_s);

/// A ParaView data collection: one <DataSet timestep="t" file="..."/> per frame, the files named
/// relative to the collection's folder. Rewritten whole (atomically) at every add, so a run that
/// is killed keeps a valid collection of the frames it wrote.
class PvdCollection {
 public:
  /// Nothing is written until the first add(). Throws InputError(path, ...) on a write failure.
  explicit PvdCollection(std::filesystem::path path);
  void add(double time_s, const std::filesystem::path& file);
  struct Entry {
    double time_s = 0.0;
    std::string file;
  };
  [[nodiscard]] const std::vector<Entry>& entries() const noexcept { return mEntries; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return mPath; }

 private:
  std::filesystem::path mPath;
  std::vector<Entry> mEntries;
};

}  // namespace rigtwin::sim
