// LAMMPS text dump writer and reader (see dump_file.hpp).
#include "rigtwin/sim/dump_file.hpp"

#include <cstdio>
#include <unordered_map>

#include "rigtwin/model/error.hpp"
#include "text_io.hpp"

namespace rigtwin::sim {

DumpWriter::DumpWriter(const std::filesystem::path& path) : mPath(path), mOut(path, std::ios::trunc) {
  if (!mOut) throw InputError(path.string(), "cannot open the dump file for writing");
  mOut.precision(17);
}

void DumpWriter::write(const DumpFrame& f) {
  if (f.time_s) mOut << "ITEM: TIME\n" << *f.time_s << '\n';
  mOut << "ITEM: TIMESTEP\n" << f.timestep << "\nITEM: NUMBER OF ATOMS\n" << f.size() << "\n";
  mOut << "ITEM: BOX BOUNDS ff ff ff\n";
  for (const auto& b : f.box_m) mOut << b[0] << ' ' << b[1] << '\n';
  mOut << "ITEM: ATOMS id type radius x y z vx vy vz\n";
  for (std::size_t i = 0; i < f.size(); ++i) {
    const bool v = f.has_velocities;
    mOut << f.id[i] << ' ' << f.type[i] << ' ' << f.radius_m[i] << ' ' << f.x_m[i] << ' ' << f.y_m[i] << ' '
         << f.z_m[i] << ' ' << (v ? f.vx_m_s[i] : 0.0) << ' ' << (v ? f.vy_m_s[i] : 0.0) << ' '
         << (v ? f.vz_m_s[i] : 0.0) << '\n';
  }
  mOut.flush();
  if (!mOut) throw InputError(mPath.string(), "write failed (disk full?)");
}

std::vector<DumpFrame> parse_dump(std::string_view text, const std::string& name) {
  std::vector<std::string_view> lines;
  for (std::size_t p = 0; p < text.size();) {
    const std::size_t e = text.find('\n', p);
    std::string_view ln = text.substr(p, e == std::string_view::npos ? std::string_view::npos : e - p);
    if (!ln.empty() && ln.back() == '\r') ln.remove_suffix(1);
    lines.push_back(ln);
    p = e == std::string_view::npos ? text.size() : e + 1;
  }
  auto where = [&](std::size_t i) { return name + ":" + std::to_string(i + 1); };
  auto need = [&](std::size_t i) {
    if (i >= lines.size()) throw InputError(where(i), "file ends inside a dump frame");
    return lines[i];
  };
  auto num = [&](std::size_t i, std::string_view t) {
    double v = 0.0;
    if (!detail::to_double(t, v)) throw InputError(where(i), "expected a number, got '" + std::string(t) + "'");
    return v;
  };
  auto integer = [&](std::size_t i, std::string_view t) {
    std::int64_t v = 0;
    if (!detail::to_int64(t, v)) throw InputError(where(i), "expected an integer, got '" + std::string(t) + "'");
    return v;
  };
  std::vector<DumpFrame> frames;
  std::size_t i = 0;
  while (i < lines.size()) {
    if (detail::split_ws(lines[i]).empty()) {
      ++i;
      continue;
    }
    DumpFrame f;
    if (lines[i].rfind("ITEM: TIME", 0) == 0 && lines[i].rfind("ITEM: TIMESTEP", 0) != 0) {
      const auto t = detail::split_ws(need(i + 1));
      f.time_s = num(i + 1, t.empty() ? std::string_view() : t[0]);
      i += 2;
    }
    if (need(i).rfind("ITEM: TIMESTEP", 0) != 0) throw InputError(where(i), "expected 'ITEM: TIMESTEP'");
    f.timestep = integer(i + 1, detail::split_ws(need(i + 1)).empty() ? "" : detail::split_ws(need(i + 1))[0]);
    if (need(i + 2).rfind("ITEM: NUMBER OF ATOMS", 0) != 0) throw InputError(where(i + 2), "expected 'ITEM: NUMBER OF ATOMS'");
    const std::int64_t n = integer(i + 3, need(i + 3));
    if (n < 0) throw InputError(where(i + 3), "atom count must be >= 0");
    if (need(i + 4).rfind("ITEM: BOX BOUNDS", 0) != 0) throw InputError(where(i + 4), "expected 'ITEM: BOX BOUNDS'");
    for (std::size_t k = 0; k < 3; ++k) {
      const auto t = detail::split_ws(need(i + 5 + k));
      if (t.size() < 2) throw InputError(where(i + 5 + k), "expected 'lo hi'");
      f.box_m[k] = {num(i + 5 + k, t[0]), num(i + 5 + k, t[1])};
    }
    const std::size_t hdr = i + 8;
    if (need(hdr).rfind("ITEM: ATOMS", 0) != 0) throw InputError(where(hdr), "expected 'ITEM: ATOMS ...'");
    const auto cols = detail::split_ws(need(hdr).substr(11));
    std::unordered_map<std::string_view, std::size_t> col;
    for (std::size_t k = 0; k < cols.size(); ++k) col.emplace(cols[k], k);
    auto find = [&](std::string_view c) { const auto it = col.find(c); return it == col.end() ? cols.size() : it->second; };
    const std::size_t cid = find("id"), ctype = find("type"), cr = find("radius"), cd = find("diameter"),
                      cx = find("x"), cy = find("y"), cz = find("z"), cvx = find("vx"), cvy = find("vy"),
                      cvz = find("vz");
    if (cid == cols.size() || (cr == cols.size() && cd == cols.size()) || cx == cols.size() || cy == cols.size() ||
        cz == cols.size()) {
      throw InputError(where(hdr), "the ATOMS columns must include id, radius (or diameter), x, y and z");
    }
    f.has_velocities = cvx != cols.size() && cvy != cols.size() && cvz != cols.size();
    const auto count = static_cast<std::size_t>(n);
    for (std::size_t a = 0; a < count; ++a) {
      const std::size_t li = hdr + 1 + a;
      const auto t = detail::split_ws(need(li));
      if (t.size() != cols.size()) {
        throw InputError(where(li), "expected " + std::to_string(cols.size()) + " columns, got " + std::to_string(t.size()));
      }
      f.id.push_back(integer(li, t[cid]));
      f.type.push_back(ctype == cols.size() ? 1u : static_cast<std::uint32_t>(integer(li, t[ctype])));
      const double r = cr != cols.size() ? num(li, t[cr]) : 0.5 * num(li, t[cd]);
      if (!(r > 0.0)) throw InputError(where(li), "radius must be > 0");
      f.radius_m.push_back(r);
      f.x_m.push_back(num(li, t[cx]));
      f.y_m.push_back(num(li, t[cy]));
      f.z_m.push_back(num(li, t[cz]));
      f.vx_m_s.push_back(f.has_velocities ? num(li, t[cvx]) : 0.0);
      f.vy_m_s.push_back(f.has_velocities ? num(li, t[cvy]) : 0.0);
      f.vz_m_s.push_back(f.has_velocities ? num(li, t[cvz]) : 0.0);
    }
    frames.push_back(std::move(f));
    i = hdr + 1 + count;
  }
  if (frames.empty()) throw InputError(name, "no dump frame ('ITEM: TIMESTEP') in the file");
  return frames;
}

DumpFrame read_last_dump_frame(const std::filesystem::path& path) {
  auto frames = parse_dump(detail::slurp(path), path.string());
  return std::move(frames.back());
}

}  // namespace rigtwin::sim
