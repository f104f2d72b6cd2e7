#pragma once
// LAMMPS-style data files, as the peers read them (shared/peers/gen_init.py, phi.py --todata;
// LAMMPS `atom_style sphere`, LIGGGHTS `atom_style granular`): a title line, header counts
// ("N atoms", "N atom types"), box bounds ("lo hi xlo xhi" ...), then an `Atoms` section whose
// lines are `id type diameter density x y z` (SI), optionally followed by image flags (which must
// be 0: the container is not periodic), and an optional `Velocities` section
// `id vx vy vz wx wy wz`. Anything else is an error naming "file:line".
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace rigtwin::sim {

struct DataFile {
  std::string title;                          ///< first line, without the newline
  std::size_t atom_types = 1;
  std::array<double, 2> x_bounds_m{}, y_bounds_m{}, z_bounds_m{};
  // One entry per atom, in file order.
  std::vector<std::int64_t> id;
  std::vector<std::uint32_t> type;            ///< 1-based, as in the file
  std::vector<double> diameter_m;
  std::vector<double> density_kg_m3;
  std::vector<double> x_m, y_m, z_m;
  /// From a `Velocities` section, in the same order as the atoms (zeros when absent).
  std::vector<double> vx_m_s, vy_m_s, vz_m_s, wx_rad_s, wy_rad_s, wz_rad_s;
  bool has_velocities = false;

  [[nodiscard]] std::size_t size() const noexcept { return id.size(); }
};

/// Parses the text of a data file; `name` is used in error locations ("name:line").
/// Throws rigtwin::InputError("name:line", what was expected and what was found).
[[nodiscard]] DataFile parse_data_file(std::string_view text, const std::string& name);
/// Reads a file (throws InputError(path, ...) if it cannot be opened).
[[nodiscard]] DataFile read_data_file(const std::filesystem::path& path);

/// Writes a data file that LAMMPS, LIGGGHTS, phi.py and read_data_file() read back; with
/// velocities when `data.has_velocities`. Doubles are written with 17 significant digits, so a
/// round trip is exact. The file is written to a temporary beside `path` and renamed, so a
/// failed write leaves nothing half-written.
void write_data_file(const std::filesystem::path& path, const DataFile& data);

}  // namespace rigtwin::sim
