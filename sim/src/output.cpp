// VTK, dump and CSV outputs (see output.hpp).
#include "rigtwin/sim/output.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <sstream>

#include "rigtwin/model/error.hpp"
#include "text_io.hpp"

namespace rigtwin::sim {

void write_vtk_particles(const std::filesystem::path& path, const ParticleStore& p, double time_s) {
  const std::size_t n = p.size();
  std::ostringstream o;
  o.precision(17);
  o << "# vtk DataFile Version 3.0\nrigtwin particles t_s=" << time_s << "\nASCII\nDATASET POLYDATA\n";
  o << "POINTS " << n << " double\n";
  for (const Vec3& x : p.positions()) o << x.x << ' ' << x.y << ' ' << x.z << '\n';
  o << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t i = 0; i < n; ++i) o << "1 " << i << '\n';
  o << "POINT_DATA " << n << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (const double r : p.radii()) o << r << '\n';
  o << "VECTORS velocity double\n";
  for (const Vec3& v : p.velocities()) o << v.x << ' ' << v.y << ' ' << v.z << '\n';
  o << "VECTORS angular_velocity double\n";
  for (const Vec3& w : p.angular_velocities()) o << w.x << ' ' << w.y << ' ' << w.z << '\n';
  o << "SCALARS id long 1\nLOOKUP_TABLE default\n";
  for (const std::int64_t id : p.ids()) o << id << '\n';
  o << "SCALARS type int 1\nLOOKUP_TABLE default\n";
  for (const std::uint32_t t : p.types()) o << t << '\n';
  detail::write_atomically(path, o.str());
}

ContainerMesh container_mesh(const ContainerShape& s, const std::filesystem::path& where) {
  if (!(s.radius_m > 0.0) || !(s.height_m > 0.0) || s.segments < 3) {
    throw InputError(where.string(), "container shape needs radius > 0, height > 0 and >= 3 segments");
  }
  const auto m = static_cast<std::size_t>(s.segments);
  ContainerMesh mesh;
  auto ring = [&](double z, const Vec3& d) {
    for (std::size_t k = 0; k < m; ++k) {
      const double a = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(m);
      mesh.points.push_back({d.x + s.radius_m * std::cos(a), d.y + s.radius_m * std::sin(a), z + d.z});
    }
  };
  ring(s.floor_z_m, s.displacement_m);                      // side, bottom: 0 .. m-1
  ring(s.floor_z_m + s.height_m, s.displacement_m);         // side, top:    m .. 2m-1
  ring(s.floor_z_m, s.floor_displacement_m);                // floor:       2m .. 3m-1
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t k1 = (k + 1) % m;
    mesh.polygons.push_back({k, k1, m + k1, m + k});
  }
  std::vector<std::size_t> floor(m), lid(m);
  for (std::size_t k = 0; k < m; ++k) {
    floor[k] = 2 * m + k;
    lid[k] = m + k;
  }
  mesh.polygons.push_back(std::move(floor));
  if (s.with_lid) mesh.polygons.push_back(std::move(lid));
  return mesh;
}

void write_vtk_container(const std::filesystem::path& path, const ContainerShape& s) {
  const ContainerMesh mesh = container_mesh(s, path);
  std::ostringstream o;
  o.precision(17);
  o << "# vtk DataFile Version 3.0\nrigtwin container\nASCII\nDATASET POLYDATA\n";
  o << "POINTS " << mesh.points.size() << " double\n";
  for (const Vec3& x : mesh.points) o << x.x << ' ' << x.y << ' ' << x.z << '\n';
  std::size_t size = 0;
  for (const auto& poly : mesh.polygons) size += 1 + poly.size();
  o << "POLYGONS " << mesh.polygons.size() << ' ' << size << '\n';
  for (const auto& poly : mesh.polygons) {
    o << poly.size();
    for (const std::size_t k : poly) o << ' ' << k;
    o << '\n';
  }
  detail::write_atomically(path, o.str());
}

DumpFrame make_dump_frame(const ParticleStore& p, std::int64_t timestep,
                          const std::array<std::array<double, 2>, 3>& box_m, std::optional<double> time_s) {
  DumpFrame f;
  f.time_s = time_s;
  f.timestep = timestep;
  f.box_m = box_m;
  f.has_velocities = true;
  const std::size_t n = p.size();
  // Sorted by id, so frames of a run line up whatever spatial order the engine keeps.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.ids()[a] < p.ids()[b]; });
  for (auto* v : {&f.radius_m, &f.x_m, &f.y_m, &f.z_m, &f.vx_m_s, &f.vy_m_s, &f.vz_m_s}) v->reserve(n);
  for (const std::size_t i : order) {
    f.id.push_back(p.ids()[i]);
    f.type.push_back(p.types()[i] + 1);
    f.radius_m.push_back(p.radii()[i]);
    f.x_m.push_back(p.positions()[i].x);
    f.y_m.push_back(p.positions()[i].y);
    f.z_m.push_back(p.positions()[i].z);
    f.vx_m_s.push_back(p.velocities()[i].x);
    f.vy_m_s.push_back(p.velocities()[i].y);
    f.vz_m_s.push_back(p.velocities()[i].z);
  }
  return f;
}

CsvSeriesWriter::CsvSeriesWriter(const std::filesystem::path& path, std::vector<std::string> columns)
    : mPath(path), mColumns(std::move(columns)), mOut(path, std::ios::trunc) {
  if (!mOut) throw InputError(path.string(), "cannot open the CSV file for writing");
  mOut.precision(17);
  for (std::size_t k = 0; k < mColumns.size(); ++k) mOut << (k ? "," : "") << mColumns[k];
  mOut << '\n';
  mOut.flush();
}

void CsvSeriesWriter::row(const std::vector<double>& values) {
  if (values.size() != mColumns.size()) {
    throw InputError(mPath.string(), "row has " + std::to_string(values.size()) + " values for " +
                                         std::to_string(mColumns.size()) + " columns");
  }
  for (std::size_t k = 0; k < values.size(); ++k) mOut << (k ? "," : "") << values[k];
  mOut << '\n';
  mOut.flush();
  if (!mOut) throw InputError(mPath.string(), "write failed (disk full?)");
}

void write_particle_state_csv(const std::filesystem::path& path, const ParticleStore& p) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.ids()[a] < p.ids()[b]; });
  std::ostringstream o;
  o.precision(17);
  o << "id,type,radius_m,mass_kg,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s\n";
  for (const std::size_t i : order) {
    const Vec3& x = p.positions()[i];
    const Vec3& v = p.velocities()[i];
    const Vec3& w = p.angular_velocities()[i];
    o << p.ids()[i] << ',' << p.types()[i] << ',' << p.radii()[i] << ',' << p.masses()[i] << ',' << x.x << ',' << x.y
      << ',' << x.z << ',' << v.x << ',' << v.y << ',' << v.z << ',' << w.x << ',' << w.y << ',' << w.z << '\n';
  }
  detail::write_atomically(path, o.str());
}

}  // namespace rigtwin::sim
