#pragma once
// LAMMPS-style text dumps ("ITEM: TIME" when the time is known, as LAMMPS writes it with
// `dump_modify time yes` and OVITO reads it as the frame's Time attribute; "ITEM: TIMESTEP", "ITEM: NUMBER OF ATOMS", "ITEM: BOX BOUNDS",
// "ITEM: ATOMS id type radius x y z vx vy vz"), the format OVITO and peers/phi.py read. SI units.
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rigtwin::sim {

struct DumpFrame {
  std::optional<double> time_s;  ///< simulated time; written as ITEM: TIME when set
  std::int64_t timestep = 0;
  std::array<std::array<double, 2>, 3> box_m{};  ///< x, y, z bounds (lo, hi)
  std::vector<std::int64_t> id;
  std::vector<std::uint32_t> type;   ///< 1-based (LAMMPS convention); 1 when the dump has none
  std::vector<double> radius_m, x_m, y_m, z_m;
  std::vector<double> vx_m_s, vy_m_s, vz_m_s;  ///< zeros when the dump has no velocities
  bool has_velocities = false;
  [[nodiscard]] std::size_t size() const noexcept { return id.size(); }
};

/// Appends frames to a dump file (created or truncated on open). Columns are always
/// `id type radius x y z vx vy vz`, 17 significant digits.
class DumpWriter {
 public:
  explicit DumpWriter(const std::filesystem::path& path);  ///< throws InputError(path, ...)
  void write(const DumpFrame& frame);                      ///< throws InputError on a write error
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return mPath; }

 private:
  std::filesystem::path mPath;
  std::ofstream mOut;
};

/// Every frame of a dump (an ITEM: TIME before a frame's TIMESTEP is read into time_s); columns are found by name (id, radius or diameter, x, y, z required;
/// type, vx, vy, vz optional). Errors name "name:line".
[[nodiscard]] std::vector<DumpFrame> parse_dump(std::string_view text, const std::string& name);
/// The last frame of a dump file (as phi.py uses).
[[nodiscard]] DumpFrame read_last_dump_frame(const std::filesystem::path& path);

}  // namespace rigtwin::sim
