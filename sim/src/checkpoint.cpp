// Binary checkpoints (see checkpoint.hpp).
#include "rigtwin/sim/checkpoint.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <numbers>

#include "rigtwin/model/error.hpp"
#include "text_io.hpp"

namespace rigtwin::sim {
namespace {

constexpr char cMagic[8] = {'R', 'I', 'G', 'T', 'W', 'C', 'K', 'P'};
constexpr std::uint32_t cEndianMarker = 0x01020304u;

static_assert(std::endian::native == std::endian::little, "checkpoints are written little-endian; add byte swapping");

std::uint64_t fnv1a(std::string_view s) noexcept {
  std::uint64_t h = 1469598103934665603ull;
  for (const char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    mBuf.append(b, sizeof(T));
  }
  void put_vec(const Vec3& v) { put(v.x); put(v.y); put(v.z); }
  void put_string(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    mBuf.append(s);
  }
  [[nodiscard]] std::string& buf() noexcept { return mBuf; }

 private:
  std::string mBuf;
};

class Reader {
 public:
  Reader(std::string_view data, std::string where) : mData(data), mWhere(std::move(where)) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, mData.data() + mPos, sizeof(T));
    mPos += sizeof(T);
    return v;
  }
  Vec3 get_vec() {
    const double x = get<double>(), y = get<double>(), z = get<double>();
    return {x, y, z};
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(mData.substr(mPos, n));
    mPos += n;
    return s;
  }
  void need(std::uint64_t n) const {
    if (n > mData.size() - mPos) throw InputError(mWhere, "checkpoint is truncated at byte " + std::to_string(mPos));
  }
  [[nodiscard]] std::size_t pos() const noexcept { return mPos; }

 private:
  std::string_view mData;
  std::string mWhere;
  std::size_t mPos = 0;
};

}  // namespace

ParticleStore copy_particles_exact(std::span<const std::int64_t> ids, std::span<const std::uint32_t> types,
                                   std::span<const double> radii, std::span<const double> masses,
                                   std::span<const Vec3> pos, std::span<const Vec3> vel, std::span<const Vec3> omega,
                                   std::span<const Vec3> force, std::span<const Vec3> torque) {
  ParticleStore p;
  p.reserve(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const double r = radii[i];
    const double vol = 4.0 / 3.0 * std::numbers::pi * r * r * r;
    double rho = masses[i] / vol;
    ParticleInit in{ids[i], types[i], r, rho, pos[i], vel[i], omega[i]};
    // The store computes m from (r, rho); nudge rho by ulps until that m is the stored one.
    ParticleStore probe;
    for (int k = 0; k < 8; ++k) {
      in.density_kg_m3 = rho;
      probe = ParticleStore{};
      probe.add(in);
      const double m = probe.masses()[0];
      if (m == masses[i]) break;
      rho = std::nextafter(rho, m < masses[i] ? 2.0 * rho : 0.0);
    }
    if (probe.masses()[0] != masses[i]) {
      throw InputError("particle " + std::to_string(ids[i]), "cannot reproduce the stored mass bit-for-bit");
    }
    p.add(in);
  }
  std::copy(force.begin(), force.end(), p.forces().begin());
  std::copy(torque.begin(), torque.end(), p.torques().begin());
  return p;
}

Checkpoint make_checkpoint(const Simulation& sim, std::string scene_name, std::string stage_name) {
  Checkpoint c;
  c.time_s = sim.time_s();
  c.step = sim.step_count();
  c.dt_s = sim.dt_s();
  c.time_origin_s = sim.time_origin_s();
  c.step_origin = sim.step_origin();
  c.scene_name = std::move(scene_name);
  c.stage_name = std::move(stage_name);
  const ParticleStore& p = sim.particles();
  c.particles = copy_particles_exact(p.ids(), p.types(), p.radii(), p.masses(), p.positions(), p.velocities(),
                                     p.angular_velocities(), p.forces(), p.torques());
  c.contacts = sim.contacts();
  return c;
}

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& c) {
  Writer w;
  w.buf().append(cMagic, sizeof cMagic);
  w.put(cCheckpointVersion);
  w.put(cEndianMarker);
  w.put(1.0);
  const ParticleStore& p = c.particles;
  w.put(static_cast<std::uint64_t>(p.size()));
  w.put(c.time_s);
  w.put(c.step);
  w.put(c.dt_s);
  w.put(c.time_origin_s);
  w.put(c.step_origin);
  w.put_string(c.scene_name);
  w.put_string(c.stage_name);
  w.put_string(c.rng_state);
  for (std::size_t i = 0; i < p.size(); ++i) {
    w.put(p.ids()[i]);
    w.put(p.types()[i]);
    w.put(p.radii()[i]);
    w.put(p.masses()[i]);
    w.put_vec(p.positions()[i]);
    w.put_vec(p.velocities()[i]);
    w.put_vec(p.angular_velocities()[i]);
    w.put_vec(p.forces()[i]);
    w.put_vec(p.torques()[i]);
  }
  w.put(static_cast<std::uint64_t>(c.contacts.size()));
  for (const ContactRecord& r : c.contacts) {
    w.put(r.id_i);
    w.put(r.id_j);
    w.put(r.wall);
    w.put_vec(r.tangential_m);
    w.put_vec(r.rolling_n_m);
    w.put(r.adhesive);
    w.put(r.jkr_sqrt_radius_m05);
  }
  w.put(fnv1a(w.buf()));
  detail::write_atomically(path, w.buf());
}

Checkpoint read_checkpoint(const std::filesystem::path& path) {
  const std::string data = detail::slurp(path);
  const std::string where = path.string();
  if (data.size() < sizeof cMagic + 8 || std::memcmp(data.data(), cMagic, sizeof cMagic) != 0) {
    throw InputError(where, "not a rigtwin checkpoint (bad magic)");
  }
  Reader r(std::string_view(data).substr(sizeof cMagic), where);
  const auto version = r.get<std::uint32_t>();
  if (version < 1 || version > cCheckpointVersion) {
    throw InputError(where, "checkpoint version " + std::to_string(version) + ", this build reads versions 1 to " +
                                std::to_string(cCheckpointVersion));
  }
  if (r.get<std::uint32_t>() != cEndianMarker) throw InputError(where, "checkpoint was written with another byte order");
  if (r.get<double>() != 1.0) throw InputError(where, "checkpoint has another floating-point format");
  if (data.size() < 8) throw InputError(where, "checkpoint is truncated");
  std::uint64_t stored = 0;
  std::memcpy(&stored, data.data() + data.size() - 8, 8);
  if (stored != fnv1a(std::string_view(data).substr(0, data.size() - 8))) {
    throw InputError(where, "checkpoint checksum mismatch (corrupt or truncated file)");
  }
  Checkpoint c;
  const auto n = r.get<std::uint64_t>();
  c.time_s = r.get<double>();
  c.step = r.get<std::int64_t>();
  c.dt_s = r.get<double>();
  if (version >= 2) {
    c.time_origin_s = r.get<double>();
    c.step_origin = r.get<std::int64_t>();
  } else {
    c.time_origin_s = c.time_s;
    c.step_origin = c.step;
  }
  c.scene_name = r.get_string();
  c.stage_name = r.get_string();
  c.rng_state = r.get_string();
  r.need(n * (8 + 4 + 16 + 15 * 8));
  std::vector<std::int64_t> ids(n);
  std::vector<std::uint32_t> types(n);
  std::vector<double> radii(n), masses(n);
  std::vector<Vec3> pos(n), vel(n), omg(n), f(n), tq(n);
  for (std::size_t i = 0; i < n; ++i) {
    ids[i] = r.get<std::int64_t>();
    types[i] = r.get<std::uint32_t>();
    radii[i] = r.get<double>();
    masses[i] = r.get<double>();
    pos[i] = r.get_vec();
    vel[i] = r.get_vec();
    omg[i] = r.get_vec();
    f[i] = r.get_vec();
    tq[i] = r.get_vec();
  }
  c.particles = copy_particles_exact(ids, types, radii, masses, pos, vel, omg, f, tq);
  const auto nc = r.get<std::uint64_t>();
  r.need(nc * (8 + 8 + 4 + 48 + 1 + (version >= 3 ? 8 : 0)));
  c.contacts.resize(nc);
  for (ContactRecord& k : c.contacts) {
    k.id_i = r.get<std::int64_t>();
    k.id_j = r.get<std::int64_t>();
    k.wall = r.get<std::int32_t>();
    k.tangential_m = r.get_vec();
    k.rolling_n_m = r.get_vec();
    k.adhesive = r.get<std::uint8_t>();
    if (version >= 3) k.jkr_sqrt_radius_m05 = r.get<double>();
  }
  if (r.pos() + sizeof cMagic + 8 != data.size()) throw InputError(where, "checkpoint has trailing bytes");
  return c;
}

Simulation resume(const Checkpoint& c, EngineConfig config, bool positions_only) {
  const ParticleStore& p = c.particles;
  ParticleStore copy = copy_particles_exact(p.ids(), p.types(), p.radii(), p.masses(), p.positions(), p.velocities(),
                                            p.angular_velocities(), p.forces(), p.torques());
  if (positions_only) {
    // Zero before the engine evaluates the forces, so no damping from the old velocities enters.
    for (Vec3& v : copy.velocities()) v = Vec3{};
    for (Vec3& w : copy.angular_velocities()) w = Vec3{};
    Simulation sim(std::move(config), std::move(copy), false);
    sim.restore(c.time_s, c.step, {}, c.time_origin_s, c.step_origin);
    return sim;
  }
  Simulation sim(std::move(config), std::move(copy), true);
  sim.restore(c.time_s, c.step, c.contacts, c.time_origin_s, c.step_origin);
  return sim;
}

}  // namespace rigtwin::sim
