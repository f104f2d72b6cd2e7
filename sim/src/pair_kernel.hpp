#pragma once
// PairKernel<Law>: the generic force loop, instantiated once per contact-law composition.
//
// Determinism. Every particle's force is summed in one canonical order: m g, then its pairs
// (k, i) with k < i in ascending k, then its pairs (i, j) with j > i in ascending j, then the
// walls in configuration order. Pairs out of contact add nothing (they are skipped, not added as
// zero), so the sum does not depend on which extra pairs the Verlet list holds either.
//
// Threads. At each rebuild the particles (already in spatial order) are cut into one block of
// contiguous indices per thread, of about equal work. A pair whose j lies in a later block is a
// "slot" pair: its owner thread evaluates it first (phase A) into a small slot array. After a
// barrier each thread runs the plain scatter loop over its own block (phase B): every
// particle starts from m g plus its slots from earlier blocks (ascending k), its own pairs
// scatter -F to j inside the block, its slots to later blocks are added last (they have the
// largest j), then the walls. That is exactly the canonical order, so every thread count gives
// the same bits, and one thread is simply one block with no slots. Only the few pairs that
// cross a block boundary (a layer or two of particles) need buffers, so two threads cost
// almost no extra memory.
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>
#include <vector>

#include <omp.h>

#include "cell_grid.hpp"
#include "kernel.hpp"
#include "pair_batch.hpp"
#include "rigtwin/sim/contact/composed.hpp"

namespace rigtwin::sim::detail {

template <class Law>
class PairKernel final : public KernelBase {
  using Params = typename Law::Params;
  using State = typename Law::State;
  static constexpr bool cHasState = Law::cHasState;
  static constexpr bool cHasAdhesion = Law::cHasAdhesion;
  static constexpr bool cBatched = Law::cBatched;  // pair_batch.hpp, or the scalar loop

  struct Pending {
    std::uint32_t i, j;
    State s;
  };

 public:
  explicit PairKernel(const MaterialTables& inT) : mTypes(inT.types), mWallMaterials(inT.wall_materials) {
    for (const auto& m : inT.pair) mPairParams.push_back(Law::make_params(m));
    for (const auto& m : inT.wall) mWallParams.push_back(Law::make_params(m));
  }

  double interaction_range(double inMaxReff) const override {
    double r = 0.0;
    for (const auto& p : mPairParams) r = std::max(r, Law::range_m(p, inMaxReff));
    for (const auto& p : mWallParams) r = std::max(r, Law::range_m(p, 2.0 * inMaxReff));
    return r;
  }

  void permute(std::span<const std::uint32_t> inOrder) override {
    collect_pending();
    std::vector<std::uint32_t> new_of_old(inOrder.size());
    for (std::size_t k = 0; k < inOrder.size(); ++k) new_of_old[inOrder[k]] = static_cast<std::uint32_t>(k);
    for (auto& p : mPending) {
      p.i = new_of_old[p.i];
      p.j = new_of_old[p.j];
      if (p.i > p.j) {
        std::swap(p.i, p.j);
        p.s.flip();
      }
    }
    std::sort(mPending.begin(), mPending.end(), [](const Pending& a, const Pending& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
    for (auto& w : mWallPending) {
      for (auto& e : w) e.first = new_of_old[e.first];
      std::sort(w.begin(), w.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    }
    mOffsets.clear();
    mNbr.clear();
    mState.clear();
    for (auto& w : mWalls) w = {};
    mRestored = true;  // the remapped history waits for the rebuild
  }

  void rebuild(const ParticleStore& inP, std::span<const WallRuntime> inWalls, double inSkin, int inThreads) override {
    collect_pending();
    const auto pos = inP.positions();
    const auto rad = inP.radii();
    const double range = interaction_range(inP.max_radius());
    const double extra = range + inSkin;
    Box limit = container_box(inWalls, 2.0 * inP.max_radius() + extra);
    mGrid.build(pos, 2.0 * inP.max_radius() + extra, limit, inThreads);
    mGrid.half_list(pos, rad, extra, inThreads, mOffsets, mNbr);
    const std::size_t n = inP.size();
    if constexpr (cHasState) {
      mState.assign(mNbr.size(), State{});
      std::size_t q = 0;
      for (std::size_t i = 0; i < n && q < mPending.size(); ++i) {
        for (std::uint32_t k = mOffsets[i]; k < mOffsets[i + 1] && q < mPending.size(); ++k) {
          const std::uint32_t j = mNbr[k];
          while (q < mPending.size() && (mPending[q].i < i || (mPending[q].i == i && mPending[q].j < j))) ++q;
          if (q < mPending.size() && mPending[q].i == i && mPending[q].j == j) mState[k] = mPending[q++].s;
        }
      }
    }
    mPending.clear();
    make_blocks(n, inThreads);
    // Wall lists: particles within reach of each wall, ascending index.
    mWalls.resize(inWalls.size());
    mWallPending.resize(inWalls.size());
    for (std::size_t w = 0; w < inWalls.size(); ++w) {
      WallList& list = mWalls[w];
      list.particles.clear();
      for (std::size_t i = 0; i < n; ++i) {
        if (wall_distance(inWalls[w], pos[i]) < rad[i] + extra) list.particles.push_back(static_cast<std::uint32_t>(i));
      }
      if constexpr (cHasState) {
        list.states.assign(list.particles.size(), State{});
        auto& pend = mWallPending[w];
        std::size_t q = 0;
        for (std::size_t e = 0; e < list.particles.size() && q < pend.size(); ++e) {
          while (q < pend.size() && pend[q].first < list.particles[e]) ++q;
          if (q < pend.size() && pend[q].first == list.particles[e]) list.states[e] = pend[q++].second;
        }
      }
      mWallPending[w].clear();
    }
  }

  ForceStats compute(ParticleStore& ioP, std::span<const WallRuntime> inWalls, const Vec3& inGravity, double inDt,
                     int inThreads) override {
    const std::size_t nblocks = mBlockBegin.size() > 1 ? mBlockBegin.size() - 1 : 0;
    const auto pos = ioP.positions();
    const auto vel = std::as_const(ioP).velocities();
    const auto omg = std::as_const(ioP).angular_velocities();
    const auto rad = ioP.radii();
    const auto invm = ioP.inverse_masses();
    const auto invi = ioP.inverse_inertias();
    const auto mass = ioP.masses();
    const auto type = ioP.types();
    auto force = ioP.forces();
    auto torque = ioP.torques();

    // One pair (i < j) of the half list. Returns whether it acts; the overlap ratio is only
    // divided out when it beats the running maximum (a division per contact otherwise).
    auto eval_pair = [&](std::size_t i, std::uint32_t j, State& s, typename Law::Result& out, double& ioRatio)
                         __attribute__((always_inline)) -> bool {
      const Vec3 d = pos[j] - pos[i];
      const double r2 = norm2(d);
      const double ri = rad[i], rj = rad[j];
      const double rs = ri + rj;
      const Params& prm = mPairParams[type[i] * mTypes + type[j]];
      double reach = rs;
      if constexpr (cHasAdhesion) reach += Law::range_m(prm, ri * rj / rs);
      if (r2 >= reach * reach) {
        if constexpr (cHasState) {
          if (s.live()) s.reset();
        }
        return false;
      }
      const PairSide si{ri, invm[i], invi[i], mass[i], omg[i]};
      const PairSide sj{rj, invm[j], invi[j], mass[j], omg[j]};
      contact::PairGeometry g;
      pair_geometry(g, d, vel[i] - vel[j], si, sj, inDt);
      out = Law::evaluate(prm, g, s);
      if (out.active) {
        const double rmin = std::min(ri, rj);
        if (g.overlap_m > ioRatio * rmin) ioRatio = g.overlap_m / rmin;
      }
      return out.active;
    };

    // One particle against one wall (R* = r and m* = m for a flat wall, peers/README).
    auto wall_contact = [&](const WallRuntime& wall, WallList& list, std::size_t e, double& ioRatio)
                            __attribute__((always_inline)) -> bool {
      const std::uint32_t i = list.particles[e];
      State dummy{};
      State& s = wall_state_ref(list, e, dummy);
      Vec3 nrm;
      const double dist = wall_distance(wall, pos[i], &nrm);
      const double ri = rad[i];
      const Params& prm = mWallParams[type[i] * mWallMaterials + wall.material];
      double reach = ri;
      if constexpr (cHasAdhesion) reach += Law::range_m(prm, ri);
      if (!(dist < reach)) {
        if constexpr (cHasState) {
          if (s.live()) s.reset();
        }
        return false;
      }
      contact::PairGeometry g;
      g.overlap_m = ri - dist;
      const Vec3 vr = vel[i] - wall.velocity_m_s + cross(ri * omg[i], nrm);
      const double vn = dot(vr, nrm);
      g.overlap_rate_m_s = vn;
      g.n = nrm;
      g.vt_m_s = vr - vn * nrm;
      g.w_rel_rad_s = omg[i];
      g.r_eff_m = ri;
      g.m_eff_kg = mass[i];
      g.inv_inertia_i = invi[i];
      g.mass_i = mass[i];
      g.radius_i = ri;
      g.dt_s = inDt;
      const auto res = Law::evaluate(prm, g, s);
      if (!res.active) return false;
      if (g.overlap_m > ioRatio * ri) ioRatio = g.overlap_m / ri;
      force[i] += res.force_i;
      torque[i] += res.torque_i;
      return true;
    };

    std::size_t contacts = 0, wall_contacts = 0;
    double max_ratio = 0.0;
    // Phase A: the pairs whose j lies in a later block, into their slots (their owner thread).
    // Phase B: per block, m g + the earlier blocks' slots (ascending i), then the scatter loop
    // over the block's own pairs and its slots, then the walls in configuration order.
    auto phase_a = [&](std::size_t b, std::size_t& ioContacts, double& ioRatio) {
      State dummy{};
      for (std::size_t i = mBlockBegin[b]; i < mBlockBegin[b + 1]; ++i) {
        const std::uint32_t split = split_of(i);
        for (std::uint32_t k = split; k < mOffsets[i + 1]; ++k) {
          const std::uint32_t slot = mSlotStart[i] + (k - split);
          typename Law::Result res;
          const bool on = eval_pair(i, mNbr[k], state_ref(k, dummy), res, ioRatio);
          mSlotActive[slot] = on ? 1 : 0;
          if (on) {
            ++ioContacts;
            mSlot[slot] = {res.force_i, res.torque_i, res.torque_j};
          }
        }
      }
    };
    // m g + the earlier blocks' slots (ascending i) for every particle of [lo, hi).
    auto init_block = [&](std::size_t lo, std::size_t hi) {
      for (std::size_t i = lo; i < hi; ++i) {
        Vec3 fi = mass[i] * inGravity, ti{};
        for (std::uint32_t r = mRevStart[i]; r < mRevStart[i + 1]; ++r) {
          const std::uint32_t slot = mRevSlot[r];
          if (!mSlotActive[slot]) continue;
          fi -= mSlot[slot].f;
          ti += mSlot[slot].tj;
        }
        force[i] = fi;
        torque[i] = ti;
      }
    };
    // i's slots to later blocks: they have the largest j, so they come after its own pairs.
    auto add_own_slots = [&](std::size_t i, Vec3& ioF, Vec3& ioT) __attribute__((always_inline)) {
      for (std::uint32_t slot = mSlotStart[i]; slot < mSlotStart[i + 1]; ++slot) {
        if (!mSlotActive[slot]) continue;
        ioF += mSlot[slot].f;
        ioT += mSlot[slot].ti;
      }
    };
    auto walls_of_block = [&](std::size_t lo, std::size_t hi, std::size_t& ioWallContacts, double& ioRatio) {
      for (std::size_t w = 0; w < inWalls.size() && w < mWalls.size(); ++w) {
        WallList& list = mWalls[w];
        const auto first = std::lower_bound(list.particles.begin(), list.particles.end(), static_cast<std::uint32_t>(lo));
        const auto last = std::lower_bound(first, list.particles.end(), static_cast<std::uint32_t>(hi));
        for (auto it = first; it != last; ++it) {
          const auto e = static_cast<std::size_t>(it - list.particles.begin());
          if (wall_contact(inWalls[w], list, e, ioRatio)) ++ioWallContacts;
        }
      }
    };
    auto phase_b = [&](std::size_t b, std::size_t& ioContacts, std::size_t& ioWallContacts, double& ioRatio) {
      const std::size_t lo = mBlockBegin[b], hi = mBlockBegin[b + 1];
      init_block(lo, hi);
      State dummy{};
      for (std::size_t i = lo; i < hi; ++i) {
        Vec3 fi = force[i], ti = torque[i];
        const std::uint32_t split = split_of(i);
        for (std::uint32_t k = mOffsets[i]; k < split; ++k) {
          const std::uint32_t j = mNbr[k];
          typename Law::Result res;
          if (!eval_pair(i, j, state_ref(k, dummy), res, ioRatio)) continue;
          ++ioContacts;
          fi += res.force_i;
          ti += res.torque_i;
          force[j] -= res.force_i;
          torque[j] += res.torque_j;
        }
        add_own_slots(i, fi, ti);
        force[i] = fi;
        torque[i] = ti;
      }
      walls_of_block(lo, hi, ioWallContacts, ioRatio);
    };

    // The same two phases through PairBatch (pair_batch.hpp) for the batched laws (Law::cBatched): pass 1
    // collects the touching entries of a run of particles, pass 2 evaluates them lane-parallel,
    // pass 3 below scatters them in exactly the scalar loop's order.
    PairInputs in{pos, vel, omg, rad, invm, invi, mass, type, mTypes};
    const std::span<State> states(mState);
    const std::span<const Params> params(mPairParams);
    if constexpr (cBatched) {
      if (mBatches.size() < nblocks) mBatches.resize(nblocks);
    }
    // (Generic lambdas: instantiated only where called, i.e. only for batched laws.)
    // Pass 3, common part: entry c's history goes back to its list slot (reset when the pair
    // turned out not to overlap); a contact counts and may raise the largest overlap ratio.
    auto take = [&](const auto& inBatch, std::size_t c, std::size_t& ioContacts, double& ioRatio)
                    __attribute__((always_inline)) -> bool {
      const bool on = inBatch.touching(c);
      if constexpr (cHasState) mState[inBatch.k(c)] = on ? inBatch.state(c) : State{};
      if (!on) return false;
      ++ioContacts;
      const double rmin = inBatch.min_radius_m(c);
      if (inBatch.overlap_m(c) > ioRatio * rmin) ioRatio = inBatch.overlap_m(c) / rmin;
      return true;
    };
    auto phase_a_batched = [&](auto& ioBatches, std::size_t b, std::size_t& ioContacts, double& ioRatio) {
      auto& batch = ioBatches[b];
      const std::size_t lo = mBlockBegin[b], hi = mBlockBegin[b + 1];
      std::fill(mSlotActive.begin() + mSlotStart[lo], mSlotActive.begin() + mSlotStart[hi], std::uint8_t{0});
      for (std::size_t i = lo; i < hi;) {
        batch.clear();
        for (; i < hi && batch.size() < PairBatch<Law>::cFlush; ++i) {
          if (mSlotStart[i + 1] == mSlotStart[i]) continue;
          batch.collect(static_cast<std::uint32_t>(i), split_of(i), mOffsets[i + 1], mNbr, in, states);
        }
        batch.evaluate(in, params, states, inDt);
        for (std::size_t c = 0; c < batch.size(); ++c) {
          if (!take(batch, c, ioContacts, ioRatio)) continue;
          const std::uint32_t p = batch.i(c);
          const std::uint32_t slot = mSlotStart[p] + (batch.k(c) - split_of(p));
          mSlotActive[slot] = 1;
          mSlot[slot] = {batch.force_i(c), batch.torque_i(c), batch.torque_j(c)};
        }
      }
    };
    auto phase_b_batched = [&](auto& ioBatches, std::size_t b, std::size_t& ioContacts, std::size_t& ioWallContacts,
                               double& ioRatio) {
      auto& batch = ioBatches[b];
      const std::size_t lo = mBlockBegin[b], hi = mBlockBegin[b + 1];
      init_block(lo, hi);
      for (std::size_t i = lo; i < hi;) {
        batch.clear();
        const std::size_t first = i;
        for (; i < hi && batch.size() < PairBatch<Law>::cFlush; ++i) {
          batch.collect(static_cast<std::uint32_t>(i), mOffsets[i], split_of(i), mNbr, in, states);
        }
        batch.evaluate(in, params, states, inDt);
        std::size_t c = 0;
        for (std::size_t p = first; p < i; ++p) {
          Vec3 fi = force[p], ti = torque[p];
          for (; c < batch.size() && batch.i(c) == p; ++c) {
            if (!take(batch, c, ioContacts, ioRatio)) continue;
            const std::uint32_t j = batch.j(c);
            const Vec3 f = batch.force_i(c);
            fi += f;
            ti += batch.torque_i(c);
            force[j] -= f;
            torque[j] += batch.torque_j(c);
          }
          add_own_slots(p, fi, ti);
          force[p] = fi;
          torque[p] = ti;
        }
      }
      walls_of_block(lo, hi, ioWallContacts, ioRatio);
    };

    // The block's two phases through the batched or the scalar loop, one dispatch for both.
    auto run_a = [&](std::size_t b, std::size_t& ioContacts, double& ioRatio) __attribute__((always_inline)) {
      if constexpr (cBatched) phase_a_batched(mBatches, b, ioContacts, ioRatio);
      else phase_a(b, ioContacts, ioRatio);
    };
    auto run_b = [&](std::size_t b, std::size_t& ioContacts, std::size_t& ioWallContacts, double& ioRatio)
                     __attribute__((always_inline)) {
      if constexpr (cBatched) phase_b_batched(mBatches, b, ioContacts, ioWallContacts, ioRatio);
      else phase_b(b, ioContacts, ioWallContacts, ioRatio);
    };
    if (nblocks <= 1 || inThreads <= 1) {
      for (std::size_t b = 0; b < nblocks; ++b) run_a(b, contacts, max_ratio);
      for (std::size_t b = 0; b < nblocks; ++b) run_b(b, contacts, wall_contacts, max_ratio);
    } else {
      // The reduction variables are each thread's private copies inside the region.
#pragma omp parallel num_threads(inThreads) reduction(max : max_ratio) reduction(+ : contacts, wall_contacts)
      {
        const auto t = static_cast<std::size_t>(omp_get_thread_num());
        const auto nt = static_cast<std::size_t>(omp_get_num_threads());
        for (std::size_t b = t; b < nblocks; b += nt) run_a(b, contacts, max_ratio);
#pragma omp barrier
        for (std::size_t b = t; b < nblocks; b += nt) run_b(b, contacts, wall_contacts, max_ratio);
      }
    }
    ForceStats st;
    st.pair_contacts = contacts;
    st.wall_contacts = wall_contacts;
    st.max_overlap_ratio = max_ratio;
    return st;
  }

  std::vector<ContactRecord> contacts(const ParticleStore& inP) const override {
    std::vector<ContactRecord> out;
    if constexpr (cHasState) {
      const auto ids = inP.ids();
      auto fill = [](ContactRecord& r, const State& s) {
        if constexpr (requires { s.tangential.spring_m; }) r.tangential_m = s.tangential.spring_m;
        if constexpr (requires { s.rolling.torque_n_m; }) r.rolling_n_m = s.rolling.torque_n_m;
        if constexpr (requires { s.adhesion.bonded; }) r.adhesive = s.adhesion.bonded;
      };
      for (std::size_t i = 0; i + 1 < mOffsets.size(); ++i) {
        for (std::uint32_t k = mOffsets[i]; k < mOffsets[i + 1]; ++k) {
          if (!mState[k].live()) continue;
          ContactRecord r;
          r.id_i = ids[i];
          r.id_j = ids[mNbr[k]];
          State s = mState[k];
          if (r.id_i > r.id_j) {  // canonical: smaller id first
            std::swap(r.id_i, r.id_j);
            s.flip();
          }
          fill(r, s);
          out.push_back(r);
        }
      }
      for (std::size_t w = 0; w < mWalls.size(); ++w) {
        for (std::size_t e = 0; e < mWalls[w].particles.size(); ++e) {
          if (!mWalls[w].states[e].live()) continue;
          ContactRecord r;
          r.id_i = ids[mWalls[w].particles[e]];
          r.wall = static_cast<std::int32_t>(w);
          fill(r, mWalls[w].states[e]);
          out.push_back(r);
        }
      }
      std::sort(out.begin(), out.end(), [](const ContactRecord& a, const ContactRecord& b) {
        return a.wall != b.wall ? a.wall < b.wall : (a.id_i != b.id_i ? a.id_i < b.id_i : a.id_j < b.id_j);
      });
    }
    (void)inP;
    return out;
  }

  void restore(const ParticleStore& inP, const std::vector<ContactRecord>& inRecords) override {
    mPending.clear();
    for (auto& w : mWallPending) w.clear();
    if constexpr (cHasState) {
      const auto ids = inP.ids();
      std::vector<std::pair<std::int64_t, std::uint32_t>> index(ids.size());
      for (std::size_t i = 0; i < ids.size(); ++i) index[i] = {ids[i], static_cast<std::uint32_t>(i)};
      std::sort(index.begin(), index.end());
      auto find = [&](std::int64_t id) -> std::int64_t {
        auto it = std::lower_bound(index.begin(), index.end(), std::make_pair(id, std::uint32_t{0}));
        return (it != index.end() && it->first == id) ? static_cast<std::int64_t>(it->second) : -1;
      };
      auto make = [](const ContactRecord& r) {
        State s{};
        if constexpr (requires { s.tangential.spring_m; }) s.tangential.spring_m = r.tangential_m;
        if constexpr (requires { s.rolling.torque_n_m; }) s.rolling.torque_n_m = r.rolling_n_m;
        if constexpr (requires { s.adhesion.bonded; }) s.adhesion.bonded = r.adhesive;
        return s;
      };
      for (const auto& r : inRecords) {
        const std::int64_t i = find(r.id_i);
        if (i < 0) continue;
        if (r.wall >= 0) {
          if (static_cast<std::size_t>(r.wall) >= mWallPending.size()) mWallPending.resize(static_cast<std::size_t>(r.wall) + 1);
          mWallPending[static_cast<std::size_t>(r.wall)].push_back({static_cast<std::uint32_t>(i), make(r)});
          continue;
        }
        const std::int64_t j = find(r.id_j);
        if (j < 0) continue;
        Pending p{static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), make(r)};
        if (p.i > p.j) {
          std::swap(p.i, p.j);
          p.s.flip();
        }
        mPending.push_back(p);
      }
      std::sort(mPending.begin(), mPending.end(), [](const Pending& a, const Pending& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
      for (auto& w : mWallPending) std::sort(w.begin(), w.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    }
    mRestored = true;
    mOffsets.clear();
    mNbr.clear();
    mState.clear();
    for (auto& w : mWalls) w = {};
  }

  std::size_t memory_bytes() const override {
    std::size_t b = (mOffsets.capacity() + mNbr.capacity() + mSlotStart.capacity() + mRevStart.capacity() +
                     mRevSlot.capacity()) * sizeof(std::uint32_t);
    if constexpr (cHasState) b += mState.capacity() * sizeof(State);
    b += mSlot.capacity() * sizeof(SlotResult) + mSlotActive.capacity() + mBlockBegin.capacity() * sizeof(std::size_t);
    for (const auto& w : mWalls) b += w.particles.capacity() * sizeof(std::uint32_t) + w.states.capacity() * sizeof(State);
    for (const auto& batch : mBatches) b += batch.memory_bytes();
    return b + mGrid.memory_bytes();
  }

 private:
  struct SlotResult {
    Vec3 f, ti, tj;
  };
  struct WallList {
    std::vector<std::uint32_t> particles;
    std::vector<State> states;
  };

  /// Cuts [0, n) into one block per thread of about equal work (list pairs + 2 per particle)
  /// and indexes the slot pairs that cross into later blocks.
  void make_blocks(std::size_t inN, int inThreads) {
    const std::size_t nb = std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(std::max(inThreads, 1)),
                                                                          std::max<std::size_t>(inN, 1)));
    mBlockBegin.assign(nb + 1, 0);
    mBlockBegin[nb] = inN;
    const auto work = [&](std::size_t i) { return static_cast<std::size_t>(mOffsets[i]) + 2 * i; };
    const std::size_t total = inN > 0 ? work(inN) : 0;
    for (std::size_t b = 1; b < nb; ++b) {
      std::size_t lo = mBlockBegin[b - 1], hi = inN;
      const std::size_t target = total * b / nb;
      while (lo < hi) {  // first i with work(i) >= target
        const std::size_t mid = lo + (hi - lo) / 2;
        if (work(mid) < target) lo = mid + 1; else hi = mid;
      }
      mBlockBegin[b] = lo;
    }
    mSlotStart.assign(inN + 1, 0);
    mRevStart.assign(inN + 1, 0);
    for (std::size_t b = 0; b < nb; ++b) {
      const auto end = static_cast<std::uint32_t>(mBlockBegin[b + 1]);
      for (std::size_t i = mBlockBegin[b]; i < mBlockBegin[b + 1]; ++i) {
        const auto first = mNbr.begin() + mOffsets[i], last = mNbr.begin() + mOffsets[i + 1];
        const auto split = std::lower_bound(first, last, end);
        mSlotStart[i + 1] = mSlotStart[i] + static_cast<std::uint32_t>(last - split);
        for (auto it = split; it != last; ++it) ++mRevStart[*it + 1];
      }
    }
    for (std::size_t i = 0; i < inN; ++i) mRevStart[i + 1] += mRevStart[i];
    const std::size_t nslots = mSlotStart[inN];
    // The slot arrays follow the boundary layer: while a bed falls through its spatial order the
    // layer is wide, once settled it is a particle layer or two, so do not keep a high-water mark.
    if (mSlot.capacity() > 2 * nslots + 1024) {
      std::vector<SlotResult>().swap(mSlot);
      std::vector<std::uint8_t>().swap(mSlotActive);
      std::vector<std::uint32_t>().swap(mRevSlot);
    }
    mSlot.resize(nslots);
    mSlotActive.assign(nslots, 0);
    mRevSlot.resize(nslots);
    std::vector<std::uint32_t> fill(mRevStart.begin(), mRevStart.end() - 1);
    for (std::size_t i = 0; i < inN; ++i) {
      const std::uint32_t split = mOffsets[i + 1] - (mSlotStart[i + 1] - mSlotStart[i]);
      for (std::uint32_t k = split; k < mOffsets[i + 1]; ++k) mRevSlot[fill[mNbr[k]]++] = mSlotStart[i] + (k - split);
    }
  }

  [[nodiscard]] std::uint32_t split_of(std::size_t inI) const noexcept {
    return mOffsets[inI + 1] - (mSlotStart[inI + 1] - mSlotStart[inI]);
  }

  State& state_ref(std::uint32_t inK, State& ioDummy) noexcept {
    if constexpr (cHasState) {
      return mState[inK];
    } else {
      return ioDummy;
    }
  }
  static State& wall_state_ref(WallList& ioL, std::size_t inE, State& ioDummy) noexcept {
    if constexpr (cHasState) {
      return ioL.states[inE];
    } else {
      return ioDummy;
    }
  }

  /// Distance from the particle centre to the wall surface (inside the container > 0) and the
  /// unit normal from the particle towards the wall.
  RIGTWIN_FORCE_INLINE static double wall_distance(const WallRuntime& inW, const Vec3& inX, Vec3* outN = nullptr) noexcept {
    if (inW.kind == WallSpec::Kind::plane) {
      if (outN) *outN = -inW.normal;
      return dot(inX - inW.point, inW.normal);
    }
    const double dx = inX.x - inW.point.x, dy = inX.y - inW.point.y;
    const double rho = std::sqrt(dx * dx + dy * dy);
    if (outN) {
      const double inv = 1.0 / rho;
      *outN = rho > 0.0 ? Vec3{dx * inv, dy * inv, 0.0} : Vec3{1.0, 0.0, 0.0};
    }
    return inW.radius_m - rho;
  }

  static Box container_box(std::span<const WallRuntime> inWalls, double inMargin) noexcept {
    Box b;
    for (const auto& w : inWalls) {
      if (w.kind == WallSpec::Kind::cylinder_inner) {
        b.lo.x = std::max(b.lo.x, w.point.x - w.radius_m - inMargin);
        b.hi.x = std::min(b.hi.x, w.point.x + w.radius_m + inMargin);
        b.lo.y = std::max(b.lo.y, w.point.y - w.radius_m - inMargin);
        b.hi.y = std::min(b.hi.y, w.point.y + w.radius_m + inMargin);
      } else if (w.normal.x == 0.0 && w.normal.y == 0.0) {
        if (w.normal.z > 0.0) b.lo.z = std::max(b.lo.z, w.point.z - inMargin);
        if (w.normal.z < 0.0) b.hi.z = std::min(b.hi.z, w.point.z + inMargin);
      }
    }
    if (b.lo.x > b.hi.x) std::swap(b.lo.x, b.hi.x);
    if (b.lo.y > b.hi.y) std::swap(b.lo.y, b.hi.y);
    if (b.lo.z > b.hi.z) std::swap(b.lo.z, b.hi.z);
    return b;
  }

  /// Moves the live history of the current lists into the pending lists (sorted by (i, j)).
  void collect_pending() {
    if (mRestored) {  // a checkpoint's history waits for the first rebuild
      mRestored = false;
      return;
    }
    mPending.clear();
    if constexpr (cHasState) {
      for (std::size_t i = 0; i + 1 < mOffsets.size(); ++i) {
        for (std::uint32_t k = mOffsets[i]; k < mOffsets[i + 1]; ++k) {
          if (mState[k].live()) mPending.push_back({static_cast<std::uint32_t>(i), mNbr[k], mState[k]});
        }
      }
      mWallPending.resize(mWalls.size());
      for (std::size_t w = 0; w < mWalls.size(); ++w) {
        mWallPending[w].clear();
        for (std::size_t e = 0; e < mWalls[w].particles.size(); ++e) {
          if (mWalls[w].states[e].live()) mWallPending[w].push_back({mWalls[w].particles[e], mWalls[w].states[e]});
        }
      }
    }
  }

  std::size_t mTypes = 1, mWallMaterials = 1;
  std::vector<Params> mPairParams, mWallParams;
  CellGrid mGrid;
  std::vector<std::uint32_t> mOffsets, mNbr;
  std::vector<State> mState;
  // Blocks and slots (see the top of this file). Pair k of particle i is a slot pair when
  // k >= split(i) = mOffsets[i + 1] - (mSlotStart[i + 1] - mSlotStart[i]).
  std::vector<std::size_t> mBlockBegin;             // nblocks + 1
  std::vector<std::uint32_t> mSlotStart;            // per particle, n + 1
  std::vector<std::uint32_t> mRevStart, mRevSlot;   // slots by their j, ascending i (CSR)
  std::vector<SlotResult> mSlot;
  std::vector<std::uint8_t> mSlotActive;
  std::vector<WallList> mWalls;
  std::vector<PairBatch<Law>> mBatches;  // one per block (pair_batch.hpp); unused with adhesion
  std::vector<Pending> mPending;
  std::vector<std::vector<std::pair<std::uint32_t, State>>> mWallPending;
  bool mRestored = false;
};

}  // namespace rigtwin::sim::detail
