// Structure-of-arrays particle store (particles.hpp).
#include <algorithm>
#include <numbers>
#include <string>

#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/particles.hpp"

namespace rigtwin::sim {

void ParticleStore::reserve(std::size_t inN) {
  for (auto* v : {&mPos, &mVel, &mOmega, &mForce, &mTorque}) v->reserve(inN);
  for (auto* v : {&mRadius, &mMass, &mInvMass, &mInvInertia}) v->reserve(inN);
  mType.reserve(inN);
  mId.reserve(inN);
}

std::size_t ParticleStore::add(const ParticleInit& inP) {
  const std::string where = "particle " + std::to_string(inP.id >= 0 ? inP.id : mNextId);
  if (!(inP.radius_m > 0.0)) throw InputError(where, "radius_m must be > 0, got " + std::to_string(inP.radius_m));
  if (!(inP.density_kg_m3 > 0.0)) throw InputError(where, "density_kg_m3 must be > 0, got " + std::to_string(inP.density_kg_m3));
  const double r = inP.radius_m;
  const double m = 4.0 / 3.0 * std::numbers::pi * r * r * r * inP.density_kg_m3;
  const double inertia = 0.4 * m * r * r;  // solid sphere
  const std::int64_t id = inP.id >= 0 ? inP.id : mNextId;
  mNextId = std::max(mNextId, id + 1);
  mPos.push_back(inP.position_m);
  mVel.push_back(inP.velocity_m_s);
  mOmega.push_back(inP.angular_velocity_rad_s);
  mForce.push_back({});
  mTorque.push_back({});
  mRadius.push_back(r);
  mMass.push_back(m);
  mInvMass.push_back(1.0 / m);
  mInvInertia.push_back(1.0 / inertia);
  mType.push_back(inP.type);
  mId.push_back(id);
  return mPos.size() - 1;
}

double ParticleStore::density(std::size_t inI) const noexcept {
  const double r = mRadius[inI];
  return mMass[inI] / (4.0 / 3.0 * std::numbers::pi * r * r * r);
}

namespace {
template <class T>
void apply(std::vector<T>& ioV, std::span<const std::uint32_t> inOrder, std::vector<T>& ioScratch) {
  ioScratch.resize(ioV.size());
  for (std::size_t k = 0; k < inOrder.size(); ++k) ioScratch[k] = ioV[inOrder[k]];
  ioV.swap(ioScratch);
}
}  // namespace

void ParticleStore::permute(std::span<const std::uint32_t> inOrder) {
  std::vector<Vec3> v3;
  for (auto* v : {&mPos, &mVel, &mOmega, &mForce, &mTorque}) apply(*v, inOrder, v3);
  std::vector<double> d;
  for (auto* v : {&mRadius, &mMass, &mInvMass, &mInvInertia}) apply(*v, inOrder, d);
  std::vector<std::uint32_t> t;
  apply(mType, inOrder, t);
  std::vector<std::int64_t> ids;
  apply(mId, inOrder, ids);
}

double ParticleStore::min_radius() const noexcept {
  return mRadius.empty() ? 0.0 : *std::min_element(mRadius.begin(), mRadius.end());
}
double ParticleStore::max_radius() const noexcept {
  return mRadius.empty() ? 0.0 : *std::max_element(mRadius.begin(), mRadius.end());
}
double ParticleStore::total_mass() const noexcept {
  double m = 0.0;
  for (double x : mMass) m += x;
  return m;
}
std::size_t ParticleStore::memory_bytes() const noexcept {
  return (mPos.capacity() + mVel.capacity() + mOmega.capacity() + mForce.capacity() + mTorque.capacity()) * sizeof(Vec3) +
         (mRadius.capacity() + mMass.capacity() + mInvMass.capacity() + mInvInertia.capacity()) * sizeof(double) +
         mType.capacity() * sizeof(std::uint32_t) + mId.capacity() * sizeof(std::int64_t);
}

}  // namespace rigtwin::sim
