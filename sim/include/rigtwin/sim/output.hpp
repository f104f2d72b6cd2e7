#pragma once
// Run outputs: VTK legacy polydata for ParaView (particles with radius, velocity, angular
// velocity, id and type; the container as a surface), LAMMPS text dumps (dump_file.hpp) from the
// particle store, CSV time series and the per-particle final state as CSV. SI units everywhere;
// CSV column names carry the unit (`t_s`, `kinetic_energy_j`).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "rigtwin/sim/dump_file.hpp"
#include "rigtwin/sim/particles.hpp"
#include "rigtwin/sim/vec3.hpp"

namespace rigtwin::sim {

/// Particles as VTK legacy POLYDATA (one vertex per sphere). Point data: `radius` (m),
/// `velocity` (m/s), `angular_velocity` (rad/s), `id`, `type` (0-based). In ParaView, use the
/// Glyph filter with a sphere scaled by `radius` (scale factor 2: glyph spheres have diameter 1).
void write_vtk_particles(const std::filesystem::path& path, const ParticleStore& particles, double time_s);

/// The container as VTK legacy POLYDATA: the side wall as `segments` quads from the floor to
/// floor + height, the floor as a polygon, the lid too when `with_lid`; the side (and lid) shifted
/// by the side wall's displacement, the floor by the floor's (they differ where only the floor
/// moves, as in the peer scene S2).
struct ContainerShape {
  double radius_m = 0.0;
  double floor_z_m = 0.0;
  double height_m = 0.0;
  bool with_lid = false;
  Vec3 displacement_m{};        ///< of the side wall (and the lid)
  Vec3 floor_displacement_m{};  ///< of the floor
  int segments = 72;
};
void write_vtk_container(const std::filesystem::path& path, const ContainerShape& shape);

/// The container's surface mesh: points (side's bottom ring, side's top ring, floor ring) and
/// polygons (side quads, floor, lid). Throws InputError(`where`, ...) for a degenerate shape.
struct ContainerMesh {
  std::vector<Vec3> points;
  std::vector<std::vector<std::size_t>> polygons;
};
[[nodiscard]] ContainerMesh container_mesh(const ContainerShape& shape, const std::filesystem::path& where);

/// A dump frame from the particle store (types written 1-based, as LAMMPS does).
[[nodiscard]] DumpFrame make_dump_frame(const ParticleStore& particles, std::int64_t timestep,
                                        const std::array<std::array<double, 2>, 3>& box_m,
                                        std::optional<double> time_s = std::nullopt);

/// A CSV time series: a header of column names, then one row per sample. Values are written with
/// 17 significant digits; rows are flushed, so a crashed run keeps what it recorded.
class CsvSeriesWriter {
 public:
  CsvSeriesWriter(const std::filesystem::path& path, std::vector<std::string> columns);
  /// Throws InputError if the row has the wrong number of values or the write fails.
  void row(const std::vector<double>& values);
  [[nodiscard]] const std::vector<std::string>& columns() const noexcept { return mColumns; }

 private:
  std::filesystem::path mPath;
  std::vector<std::string> mColumns;
  std::ofstream mOut;
};

/// Final state of every particle, sorted by id: id, type, radius_m, mass_kg, x_m, y_m, z_m,
/// vx_m_s, vy_m_s, vz_m_s, wx_rad_s, wy_rad_s, wz_rad_s.
void write_particle_state_csv(const std::filesystem::path& path, const ParticleStore& particles);

}  // namespace rigtwin::sim
