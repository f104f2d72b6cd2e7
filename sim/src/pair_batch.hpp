#pragma once
// PairBatch<Law>: the pair contacts of a run of consecutive particles, evaluated lane-parallel.
//
// Why. In a settled bed about a third of the Verlet-list entries touch (the rest lie in the
// skin), so a scalar loop mispredicts its "in contact?" branch on every other entry, and each
// contact is a chain of square roots and divisions the core cannot overlap across that branch.
// Here the work is split in three passes (the same split as LAMMPS KOKKOS' / HOOMD's neighbour
// compaction):
//   1. collect: walk the lists, keep the entries whose spheres overlap, branch-free (the index is
//      always written, the count advances by 0 or 1). Entries out of contact only reset history.
//   2. evaluate: gather the kinematics into structure-of-arrays and run the contact law over all
//      kept entries in one `omp simd` loop: 8 contacts per AVX-512 instruction. The laws are
//      written branch-free for this (contact/geometry.hpp).
//   3. the caller scatters the results in the canonical order (pair_kernel.hpp), so every
//      particle's force is the same sum, in the same order, as the scalar loop had.
// Pass 2 computes each contact with the same IEEE operations in the same order as the scalar
// pair evaluation (no FMA contraction, sim/CMakeLists.txt; vector sqrt and division are exactly
// rounded), so the results do not depend on the lane a contact lands in, the batch size or the
// thread count. Only laws with Law::cBatched use it (contact/composed.hpp): adhesion acts across
// a gap and has hysteresis branches, and EPSD rolling does not vectorize; they keep the scalar
// path.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "contact_geometry.hpp"
#include "kernel_isa.hpp"
#include "rigtwin/sim/contact/composed.hpp"
#include "rigtwin/sim/particles.hpp"

namespace rigtwin::sim::detail {

/// Read-only views of the particle arrays pass 2 gathers from.
struct PairInputs {
  std::span<const Vec3> pos, vel, omg;
  std::span<const double> rad, invm, invi, mass;
  std::span<const std::uint32_t> type;
  std::size_t types = 1;
};

template <class Law>
class PairBatch {
 public:
  using State = typename Law::State;
  using Params = typename Law::Params;
  static constexpr bool cHasState = Law::cHasState;
  /// Pass 1 stops adding particles once this many contacts are waiting: the structure-of-arrays
  /// of a full batch (about 40 doubles per contact) stays within the 32 KiB L1 data cache.
  static constexpr std::size_t cFlush = 64;

  void clear() noexcept { mN = 0; }
  [[nodiscard]] std::size_t size() const noexcept { return mN; }

  /// Pass 1 for list entries [inKb, inKe) of particle inI: keeps those whose spheres overlap
  /// (r^2 < (R_i + R_j)^2; NaN positions count as overlapping, so the NaN reaches the force and
  /// the instability check). The others' history is reset (a state that was live ends here).
  RIGTWIN_FORCE_INLINE void collect(std::uint32_t inI, std::uint32_t inKb, std::uint32_t inKe, std::span<const std::uint32_t> inNbr,
                                    const PairInputs& inP, std::span<State> ioState) {
    grow(mN + (inKe - inKb));
    const Vec3 xi = inP.pos[inI];
    const double ri = inP.rad[inI];
    std::uint32_t* __restrict kk = mK.data();
    std::uint32_t* __restrict jj = mJ.data();
    std::uint32_t* __restrict ii = mI.data();
    std::uint32_t* __restrict miss = mMiss.data();
    const std::size_t n0 = mN;
    std::size_t n = n0;
    for (std::uint32_t k = inKb; k < inKe; ++k) {
      const std::uint32_t j = inNbr[k];
      const Vec3 d = inP.pos[j] - xi;
      const double rs = ri + inP.rad[j];
      // An integer 0 or 1, added: GCC turns two opposite conditional increments into the very
      // branch this pass exists to avoid, so the miss count is derived instead of counted.
      const std::size_t hit = static_cast<std::size_t>(!(norm2(d) >= rs * rs));
      kk[n] = k;
      jj[n] = j;
      ii[n] = inI;
      if constexpr (cHasState) miss[(k - inKb) - (n - n0)] = k;
      n += hit;
    }
    mN = n;
    if constexpr (cHasState) {
      // Entries out of contact lose their history. Stored without looking first: testing
      // live() loads the state (the history array is L3-sized at 10 000 particles) and the
      // loads showed up as 9 % of the loop in perf.
      const std::size_t m = (inKe - inKb) - (n - n0);
      for (std::size_t q = 0; q < m; ++q) ioState[miss[q]] = State{};
    }
  }

  /// Pass 2: gathers and evaluates every kept entry. With one parameter set (one particle type)
  /// the parameters are read once instead of gathered per lane.
  void evaluate(const PairInputs& inP, std::span<const Params> inParams, std::span<const State> inState, double inDt) {
    gather(inP, inState);
    if (inParams.size() == 1) {
      run_lanes<true>(inParams, inDt);
    } else {
      run_lanes<false>(inParams, inDt);
    }
  }

  // Pass 3 reads these, entry c in [0, size()).
  [[nodiscard]] std::uint32_t k(std::size_t c) const noexcept { return mK[c]; }
  [[nodiscard]] std::uint32_t j(std::size_t c) const noexcept { return mJ[c]; }
  [[nodiscard]] std::uint32_t i(std::size_t c) const noexcept { return mI[c]; }
  /// Whether the law acted: the overlap computed in pass 2 is > 0 (pass 1's test can keep a
  /// pair that rounds to zero overlap; it then gets no force and its history is reset).
  [[nodiscard]] bool touching(std::size_t c) const noexcept { return mOverlap[c] > 0.0; }
  [[nodiscard]] Vec3 force_i(std::size_t c) const noexcept { return {mFx[c], mFy[c], mFz[c]}; }
  [[nodiscard]] Vec3 torque_i(std::size_t c) const noexcept { return {mTix[c], mTiy[c], mTiz[c]}; }
  [[nodiscard]] Vec3 torque_j(std::size_t c) const noexcept { return {mTjx[c], mTjy[c], mTjz[c]}; }
  [[nodiscard]] double overlap_m(std::size_t c) const noexcept { return mOverlap[c]; }
  [[nodiscard]] double min_radius_m(std::size_t c) const noexcept { return std::min(mRi[c], mRj[c]); }
  [[nodiscard]] const State& state(std::size_t c) const noexcept { return mState[c]; }

  [[nodiscard]] std::size_t memory_bytes() const noexcept {
    std::size_t b = mState.capacity() * sizeof(State);
    for (const auto* v : index_arrays()) b += v->capacity() * sizeof(std::uint32_t);
    for (const auto* v : double_arrays()) b += v->capacity() * sizeof(double);
    return b;
  }

 private:
  // Every per-entry array, listed once for growing and for counting bytes.
  [[nodiscard]] auto index_arrays() const noexcept { return index_arrays_of(*this); }
  [[nodiscard]] auto index_arrays() noexcept { return index_arrays_of(*this); }
  [[nodiscard]] auto double_arrays() const noexcept { return double_arrays_of(*this); }
  [[nodiscard]] auto double_arrays() noexcept { return double_arrays_of(*this); }
  template <class Self>
  static auto index_arrays_of(Self& s) noexcept {
    return std::array{&s.mK, &s.mJ, &s.mI, &s.mPidx, &s.mMiss};
  }
  template <class Self>
  static auto double_arrays_of(Self& s) noexcept {
    return std::array{&s.mDx,    &s.mDy,    &s.mDz,    &s.mRi,    &s.mRj,    &s.mVx,  &s.mVy,  &s.mVz,  &s.mWix, &s.mWiy,
                      &s.mWiz,   &s.mWjx,   &s.mWjy,   &s.mWjz,   &s.mInvmI, &s.mInvmJ, &s.mInviI, &s.mInviJ, &s.mMassI,
                      &s.mMassJ, &s.mFx,    &s.mFy,    &s.mFz,    &s.mTix,   &s.mTiy, &s.mTiz, &s.mTjx, &s.mTjy, &s.mTjz,
                      &s.mOverlap};
  }

  RIGTWIN_FORCE_INLINE void grow(std::size_t inCap) {
    if (inCap > mK.size()) regrow(inCap);  // rare: the check is inline, the resize is not
  }
  [[gnu::noinline]] void regrow(std::size_t inCap) {
    const std::size_t cap = std::max<std::size_t>(inCap, 2 * cFlush + mK.size());
    for (auto* v : index_arrays()) v->resize(cap);
    for (auto* v : double_arrays()) v->resize(cap);
    if constexpr (cHasState) mState.resize(cap);
  }

  RIGTWIN_KERNEL_CLONES void gather(const PairInputs& inP, std::span<const State> inState) {
    for (std::size_t c = 0; c < mN; ++c) {
      const std::uint32_t i = mI[c], j = mJ[c];
      const Vec3 d = inP.pos[j] - inP.pos[i];
      mDx[c] = d.x;
      mDy[c] = d.y;
      mDz[c] = d.z;
      mRi[c] = inP.rad[i];
      mRj[c] = inP.rad[j];
      const Vec3 v = inP.vel[i] - inP.vel[j];
      mVx[c] = v.x;
      mVy[c] = v.y;
      mVz[c] = v.z;
      mWix[c] = inP.omg[i].x;
      mWiy[c] = inP.omg[i].y;
      mWiz[c] = inP.omg[i].z;
      mWjx[c] = inP.omg[j].x;
      mWjy[c] = inP.omg[j].y;
      mWjz[c] = inP.omg[j].z;
      mInvmI[c] = inP.invm[i];
      mInvmJ[c] = inP.invm[j];
      mInviI[c] = inP.invi[i];
      mInviJ[c] = inP.invi[j];
      mMassI[c] = inP.mass[i];
      mMassJ[c] = inP.mass[j];
      mPidx[c] = inP.type[i] * static_cast<std::uint32_t>(inP.types) + inP.type[j];
      if constexpr (cHasState) mState[c] = inState[mK[c]];
    }
  }

  /// The contact law over all kept entries. The geometry is the scalar pair evaluation's, term
  /// for term (pair_kernel.hpp, eval_pair), so that the bits agree.
  // Cloned per instruction set (kernel_isa.hpp): this loop is where AVX2 / AVX-512 lanes pay.
  template <bool kUniform>
  RIGTWIN_KERNEL_CLONES void run_lanes(std::span<const Params> inParams, double inDt) {
    const double* __restrict dx = mDx.data();
    const double* __restrict dy = mDy.data();
    const double* __restrict dz = mDz.data();
    const double* __restrict rad_i = mRi.data();
    const double* __restrict rad_j = mRj.data();
    const double* __restrict vx = mVx.data();
    const double* __restrict vy = mVy.data();
    const double* __restrict vz = mVz.data();
    const double* __restrict wix = mWix.data();
    const double* __restrict wiy = mWiy.data();
    const double* __restrict wiz = mWiz.data();
    const double* __restrict wjx = mWjx.data();
    const double* __restrict wjy = mWjy.data();
    const double* __restrict wjz = mWjz.data();
    const double* __restrict invm_i = mInvmI.data();
    const double* __restrict invm_j = mInvmJ.data();
    const double* __restrict invi_i = mInviI.data();
    const double* __restrict invi_j = mInviJ.data();
    const double* __restrict mass_i = mMassI.data();
    const double* __restrict mass_j = mMassJ.data();
    const std::uint32_t* __restrict pidx = mPidx.data();
    double* __restrict fx = mFx.data();
    double* __restrict fy = mFy.data();
    double* __restrict fz = mFz.data();
    double* __restrict tix = mTix.data();
    double* __restrict tiy = mTiy.data();
    double* __restrict tiz = mTiz.data();
    double* __restrict tjx = mTjx.data();
    double* __restrict tjy = mTjy.data();
    double* __restrict tjz = mTjz.data();
    double* __restrict ovl = mOverlap.data();
    State* __restrict st = mState.data();
    const Params* __restrict prm_all = inParams.data();
    const std::size_t n = mN;
#pragma GCC ivdep
    for (std::size_t c = 0; c < n; ++c) {
      const Params& prm = kUniform ? prm_all[0] : prm_all[pidx[c]];
      const PairSide si{rad_i[c], invm_i[c], invi_i[c], mass_i[c], {wix[c], wiy[c], wiz[c]}};
      const PairSide sj{rad_j[c], invm_j[c], invi_j[c], mass_j[c], {wjx[c], wjy[c], wjz[c]}};
      contact::PairGeometry g;
      pair_geometry(g, {dx[c], dy[c], dz[c]}, {vx[c], vy[c], vz[c]}, si, sj, inDt);
      State s{};
      if constexpr (cHasState) s = st[c];
      const auto res = Law::evaluate_touching(prm, g, s);
      if constexpr (cHasState) st[c] = s;
      fx[c] = res.force_i.x;
      fy[c] = res.force_i.y;
      fz[c] = res.force_i.z;
      tix[c] = res.torque_i.x;
      tiy[c] = res.torque_i.y;
      tiz[c] = res.torque_i.z;
      tjx[c] = res.torque_j.x;
      tjy[c] = res.torque_j.y;
      tjz[c] = res.torque_j.z;
      ovl[c] = g.overlap_m;
    }
  }

  std::size_t mN = 0;
  std::vector<std::uint32_t> mK, mJ, mI, mPidx, mMiss;
  std::vector<double> mDx, mDy, mDz, mRi, mRj, mVx, mVy, mVz, mWix, mWiy, mWiz, mWjx, mWjy, mWjz, mInvmI, mInvmJ, mInviI, mInviJ,
      mMassI, mMassJ;
  std::vector<double> mFx, mFy, mFz, mTix, mTiy, mTiz, mTjx, mTjy, mTjz, mOverlap;
  std::vector<State> mState;
};

}  // namespace rigtwin::sim::detail
