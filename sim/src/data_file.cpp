// LAMMPS-style data file reader and writer (see data_file.hpp).
#include "rigtwin/sim/data_file.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "rigtwin/model/error.hpp"
#include "text_io.hpp"

namespace rigtwin::sim {
namespace {

using detail::split_ws;
using detail::to_double;
using detail::to_int64;

struct Parser {
  std::string_view text;
  const std::string& name;
  std::size_t pos = 0;
  std::size_t line_no = 0;

  [[nodiscard]] std::string where() const { return name + ":" + std::to_string(line_no); }
  [[noreturn]] void fail(const std::string& msg) const { throw InputError(where(), msg); }

  // Next line with the comment (from '#') removed; false at the end.
  bool next(std::string_view& out) {
    if (pos >= text.size()) return false;
    const std::size_t e = text.find('\n', pos);
    out = text.substr(pos, e == std::string_view::npos ? std::string_view::npos : e - pos);
    pos = e == std::string_view::npos ? text.size() : e + 1;
    ++line_no;
    if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
    if (const std::size_t h = out.find('#'); h != std::string_view::npos) out = out.substr(0, h);
    return true;
  }
};

double number(const Parser& p, std::string_view tok, const char* what) {
  double v = 0.0;
  if (!to_double(tok, v)) p.fail(std::string("expected a number for ") + what + ", got '" + std::string(tok) + "'");
  return v;
}

std::int64_t integer(const Parser& p, std::string_view tok, const char* what) {
  std::int64_t v = 0;
  if (!to_int64(tok, v)) p.fail(std::string("expected an integer for ") + what + ", got '" + std::string(tok) + "'");
  return v;
}

// Reads `count` non-blank lines of a section (the blank line after the keyword is skipped).
template <class F>
void read_section(Parser& p, std::size_t count, const char* section, F&& row) {
  std::string_view ln;
  std::size_t got = 0;
  bool started = false;
  while (got < count) {
    if (!p.next(ln)) p.fail(std::string(section) + ": expected " + std::to_string(count) + " lines, file ended after " + std::to_string(got));
    const auto tok = split_ws(ln);
    if (tok.empty()) {
      if (started) p.fail(std::string(section) + ": blank line after " + std::to_string(got) + " of " + std::to_string(count) + " lines");
      continue;
    }
    started = true;
    row(tok);
    ++got;
  }
}

}  // namespace

DataFile parse_data_file(std::string_view text, const std::string& name) {
  Parser p{text, name};
  DataFile d;
  std::string_view ln;
  if (!p.next(ln)) p.fail("empty file: expected a title line");
  // The title is the raw first line (LAMMPS ignores it); keep it whole, '#' included.
  {
    const std::size_t e = text.find('\n');
    d.title = std::string(text.substr(0, e == std::string_view::npos ? text.size() : e));
    if (!d.title.empty() && d.title.back() == '\r') d.title.pop_back();
  }
  std::int64_t atoms = -1;
  bool have_atoms_section = false;
  while (p.next(ln)) {
    const auto tok = split_ws(ln);
    if (tok.empty()) continue;
    if (tok.size() == 2 && tok[1] == "atoms") {
      atoms = integer(p, tok[0], "the atom count");
      if (atoms < 0) p.fail("atom count must be >= 0");
    } else if (tok.size() == 3 && tok[1] == "atom" && tok[2] == "types") {
      const std::int64_t t = integer(p, tok[0], "the atom type count");
      if (t < 1) p.fail("atom types must be >= 1, got " + std::to_string(t));
      d.atom_types = static_cast<std::size_t>(t);
    } else if (tok.size() == 4 && (tok[2] == "xlo" || tok[2] == "ylo" || tok[2] == "zlo")) {
      const char axis = tok[2][0];
      if (tok[3] != std::string{axis} + "hi") p.fail("expected '" + std::string{axis} + "lo " + axis + "hi'");
      std::array<double, 2> b{number(p, tok[0], "the lower bound"), number(p, tok[1], "the upper bound")};
      if (!(b[1] > b[0])) p.fail("box bounds must have hi > lo");
      (axis == 'x' ? d.x_bounds_m : axis == 'y' ? d.y_bounds_m : d.z_bounds_m) = b;
    } else if (tok[0] == "Atoms") {
      if (atoms < 0) p.fail("'Atoms' section before the 'N atoms' header line");
      if (tok.size() > 1 && tok[1] != "sphere" && tok[1] != "granular") {
        p.fail("expected atom style sphere or granular (id type diameter density x y z), got '" + std::string(tok[1]) + "'");
      }
      const auto n = static_cast<std::size_t>(atoms);
      d.id.reserve(n);
      read_section(p, n, "Atoms", [&](const std::vector<std::string_view>& t) {
        if (t.size() != 7 && t.size() != 10) {
          p.fail("expected 7 columns 'id type diameter density x y z' (or 10 with image flags), got " + std::to_string(t.size()));
        }
        const std::int64_t id = integer(p, t[0], "id");
        const std::int64_t type = integer(p, t[1], "type");
        if (id < 1) p.fail("atom id must be >= 1, got " + std::to_string(id));
        if (type < 1 || static_cast<std::size_t>(type) > d.atom_types) {
          p.fail("atom type must be in 1.." + std::to_string(d.atom_types) + ", got " + std::to_string(type));
        }
        const double dia = number(p, t[2], "diameter");
        const double rho = number(p, t[3], "density");
        if (!(dia > 0.0)) p.fail("diameter must be > 0 (m), got " + std::string(t[2]));
        if (!(rho > 0.0)) p.fail("density must be > 0 (kg/m^3), got " + std::string(t[3]));
        if (t.size() == 10) {
          for (std::size_t k = 7; k < 10; ++k) {
            if (integer(p, t[k], "an image flag") != 0) p.fail("image flags must be 0 (the container is not periodic)");
          }
        }
        d.id.push_back(id);
        d.type.push_back(static_cast<std::uint32_t>(type));
        d.diameter_m.push_back(dia);
        d.density_kg_m3.push_back(rho);
        d.x_m.push_back(number(p, t[4], "x"));
        d.y_m.push_back(number(p, t[5], "y"));
        d.z_m.push_back(number(p, t[6], "z"));
      });
      have_atoms_section = true;
    } else if (tok[0] == "Velocities") {
      if (!have_atoms_section) p.fail("'Velocities' section before 'Atoms'");
      std::unordered_map<std::int64_t, std::size_t> index;
      for (std::size_t i = 0; i < d.id.size(); ++i) index.emplace(d.id[i], i);
      const std::size_t n = d.size();
      for (auto* v : {&d.vx_m_s, &d.vy_m_s, &d.vz_m_s, &d.wx_rad_s, &d.wy_rad_s, &d.wz_rad_s}) v->assign(n, 0.0);
      std::vector<char> seen(n, 0);
      read_section(p, n, "Velocities", [&](const std::vector<std::string_view>& t) {
        if (t.size() != 7) p.fail("expected 7 columns 'id vx vy vz wx wy wz', got " + std::to_string(t.size()));
        const auto it = index.find(integer(p, t[0], "id"));
        if (it == index.end()) p.fail("velocity for an id not in the Atoms section: " + std::string(t[0]));
        if (seen[it->second]) p.fail("second velocity line for id " + std::string(t[0]));
        seen[it->second] = 1;
        const std::size_t i = it->second;
        d.vx_m_s[i] = number(p, t[1], "vx");
        d.vy_m_s[i] = number(p, t[2], "vy");
        d.vz_m_s[i] = number(p, t[3], "vz");
        d.wx_rad_s[i] = number(p, t[4], "wx");
        d.wy_rad_s[i] = number(p, t[5], "wy");
        d.wz_rad_s[i] = number(p, t[6], "wz");
      });
      d.has_velocities = true;
    } else {
      p.fail("unexpected line '" + std::string(ln) + "' (expected a header line, 'Atoms' or 'Velocities')");
    }
  }
  if (atoms < 0) throw InputError(name, "no 'N atoms' header line");
  if (!have_atoms_section && atoms > 0) throw InputError(name, "no 'Atoms' section");
  {
    std::unordered_map<std::int64_t, std::size_t> seen;
    for (std::size_t i = 0; i < d.id.size(); ++i) {
      if (!seen.emplace(d.id[i], i).second) throw InputError(name, "duplicate atom id " + std::to_string(d.id[i]));
    }
  }
  if (!d.has_velocities) {
    for (auto* v : {&d.vx_m_s, &d.vy_m_s, &d.vz_m_s, &d.wx_rad_s, &d.wy_rad_s, &d.wz_rad_s}) v->assign(d.size(), 0.0);
  }
  return d;
}

DataFile read_data_file(const std::filesystem::path& path) {
  return parse_data_file(detail::slurp(path), path.string());
}

void write_data_file(const std::filesystem::path& path, const DataFile& data) {
  std::ostringstream o;
  o.precision(17);
  o << (data.title.empty() ? std::string("rigtwin data file") : data.title) << "\n\n";
  o << data.size() << " atoms\n" << data.atom_types << " atom types\n\n";
  o << data.x_bounds_m[0] << ' ' << data.x_bounds_m[1] << " xlo xhi\n";
  o << data.y_bounds_m[0] << ' ' << data.y_bounds_m[1] << " ylo yhi\n";
  o << data.z_bounds_m[0] << ' ' << data.z_bounds_m[1] << " zlo zhi\n\n";
  o << "Atoms # sphere\n\n";
  for (std::size_t i = 0; i < data.size(); ++i) {
    o << data.id[i] << ' ' << data.type[i] << ' ' << data.diameter_m[i] << ' ' << data.density_kg_m3[i] << ' '
      << data.x_m[i] << ' ' << data.y_m[i] << ' ' << data.z_m[i] << '\n';
  }
  if (data.has_velocities) {
    o << "\nVelocities\n\n";
    for (std::size_t i = 0; i < data.size(); ++i) {
      o << data.id[i] << ' ' << data.vx_m_s[i] << ' ' << data.vy_m_s[i] << ' ' << data.vz_m_s[i] << ' '
        << data.wx_rad_s[i] << ' ' << data.wy_rad_s[i] << ' ' << data.wz_rad_s[i] << '\n';
    }
  }
  detail::write_atomically(path, o.str());
}

}  // namespace rigtwin::sim
