// VTK XML PolyData and ParaView collections (see vtk_xml.hpp).
#include "rigtwin/sim/vtk_xml.hpp"

#include <bit>
#include <cstdint>
#include <span>
#include <cstring>
#include <sstream>

#include "rigtwin/model/error.hpp"
#include "text_io.hpp"

namespace rigtwin::sim {

namespace {

static_assert(std::endian::native == std::endian::little, "the .vtp writer declares byte_order=\"LittleEndian\"");

/// The appended section: each array one block (UInt64 byte count, then the bytes), its offset
/// from the first byte after the '_' that opens the section.
class AppendedData {
 public:
  template <class T>
  std::uint64_t add(const std::vector<T>& values) {
    const std::uint64_t offset = mBytes.size();
    const std::uint64_t n = values.size() * sizeof(T);
    append(&n, sizeof n);
    if (n > 0) append(values.data(), n);
    return offset;
  }
  [[nodiscard]] const std::string& bytes() const noexcept { return mBytes; }

 private:
  void append(const void* p, std::size_t n) { mBytes.append(static_cast<const char*>(p), n); }
  std::string mBytes;
};

std::string array_tag(const char* type, const char* name, int components, std::uint64_t offset) {
  std::ostringstream o;
  o << "<DataArray type=\"" << type << "\"";
  if (name[0] != '\0') o << " Name=\"" << name << "\"";
  if (components > 1) o << " NumberOfComponents=\"" << components << "\"";
  o << " format=\"appended\" offset=\"" << offset << "\"/>\n";
  return o.str();
}

std::vector<double> xyz(std::span<const Vec3> v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const Vec3& x : v) {
    out.push_back(x.x);
    out.push_back(x.y);
    out.push_back(x.z);
  }
  return out;
}

/// A whole .vtp: TimeValue, then a piece of `points` with `verts` or `polys` cells
/// (connectivity + offsets) and the point data given as pre-made tags.
void write_polydata(const std::filesystem::path& path, double time_s, const std::vector<double>& points_xyz,
                    const std::vector<std::int64_t>& connectivity, const std::vector<std::int64_t>& offsets,
                    bool verts, const std::string& point_data, AppendedData& data) {
  const std::uint64_t t_off = data.add(std::vector<double>{time_s});
  const std::uint64_t p_off = data.add(points_xyz);
  const std::uint64_t c_off = data.add(connectivity);
  const std::uint64_t o_off = data.add(offsets);
  const std::size_t n_points = points_xyz.size() / 3;
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n"
       "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
       "<PolyData>\n<FieldData>\n"
    << "<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"appended\" offset=\"" << t_off
    << "\"/>\n</FieldData>\n"
    << "<Piece NumberOfPoints=\"" << n_points << "\" NumberOfVerts=\"" << (verts ? offsets.size() : 0)
    << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" << (verts ? 0 : offsets.size()) << "\">\n";
  if (!point_data.empty()) o << "<PointData Scalars=\"radius\" Vectors=\"velocity\">\n" << point_data << "</PointData>\n";
  o << "<Points>\n" << array_tag("Float64", "", 3, p_off) << "</Points>\n"
    << (verts ? "<Verts>\n" : "<Polys>\n") << array_tag("Int64", "connectivity", 1, c_off)
    << array_tag("Int64", "offsets", 1, o_off) << (verts ? "</Verts>\n" : "</Polys>\n")
    << "</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_";
  std::string text = o.str();
  text += data.bytes();
  text += "\n</AppendedData>\n</VTKFile>\n";
  detail::write_atomically(path, text);
}

std::string xml_escaped(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

void write_vtp_particles(const std::filesystem::path& path, const ParticleStore& p, double time_s) {
  const std::size_t n = p.size();
  AppendedData data;
  std::vector<std::int32_t> types(p.types().begin(), p.types().end());
  std::string pd;
  pd += array_tag("Float64", "radius", 1, data.add(std::vector<double>(p.radii().begin(), p.radii().end())));
  pd += array_tag("Float64", "velocity", 3, data.add(xyz(p.velocities())));
  pd += array_tag("Float64", "angular_velocity", 3,
                  data.add(xyz(p.angular_velocities())));
  pd += array_tag("Int64", "id", 1, data.add(std::vector<std::int64_t>(p.ids().begin(), p.ids().end())));
  pd += array_tag("Int32", "type", 1, data.add(types));
  std::vector<std::int64_t> conn(n), offs(n);
  for (std::size_t i = 0; i < n; ++i) {
    conn[i] = static_cast<std::int64_t>(i);
    offs[i] = static_cast<std::int64_t>(i + 1);
  }
  write_polydata(path, time_s, xyz(p.positions()), conn, offs, true,
                 pd, data);
}

void write_vtp_container(const std::filesystem::path& path, const ContainerShape& s, double time_s) {
  const ContainerMesh mesh = container_mesh(s, path);
  std::vector<std::int64_t> conn, offs;
  for (const auto& poly : mesh.polygons) {
    for (const std::size_t k : poly) conn.push_back(static_cast<std::int64_t>(k));
    offs.push_back(static_cast<std::int64_t>(conn.size()));
  }
  AppendedData data;
  write_polydata(path, time_s, xyz(mesh.points), conn, offs, false, std::string(), data);
}

PvdCollection::PvdCollection(std::filesystem::path path) : mPath(std::move(path)) {}

void PvdCollection::add(double time_s, const std::filesystem::path& file) {
  std::string name = file.lexically_relative(mPath.parent_path()).generic_string();
  if (name.empty() || name.rfind("..", 0) == 0) name = file.generic_string();
  // A second file at the same time (the final state right after a frame) replaces the first:
  // one timestep, one dataset.
  if (!mEntries.empty() && mEntries.back().time_s == time_s) mEntries.back().file = std::move(name);
  else mEntries.push_back({time_s, std::move(name)});
  std::ostringstream o;
  o.precision(17);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
       "<Collection>\n";
  for (const Entry& e : mEntries)
    o << "<DataSet timestep=\"" << e.time_s << "\" group=\"\" part=\"0\" file=\"" << xml_escaped(e.file) << "\"/>\n";
  o << "</Collection>\n</VTKFile>\n";
  detail::write_atomically(mPath, o.str());
}

}  // namespace rigtwin::sim
