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
//
// What is here depends on the law: the pair and wall loops, and moving the law's States. The
// rest is compiled once, not once per composition: the blocks and slots (pair_blocks.hpp), the
// contact and wall geometry (contact_geometry.hpp), the bookkeeping of the history carried over
// a rebuild (contact_history.hpp). Each law's State saves and loads its own checkpoint fields
// (State::save / load, contact/composed.hpp), so nothing here names a law's fields.
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>
#include <vector>

#include <omp.h>

#include "cell_grid.hpp"
#include "contact_geometry.hpp"
#include "contact_history.hpp"
#include "kernel.hpp"
#include "kernel_isa.hpp"
#include "pair_batch.hpp"
#include "pair_blocks.hpp"
#include "rigtwin/sim/contact/composed.hpp"

namespace rigtwin::sim::detail {

template <class Law>
class PairKernel final : public KernelBase {
  using Params = typename Law::Params;
  using State = typename Law::State;
  static constexpr bool cHasState = Law::cHasState;
  static constexpr bool cHasAdhesion = Law::cHasAdhesion;
  static constexpr bool cBatched = Law::cBatched;  // pair_batch.hpp, or the scalar loop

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
    mPending.renumber(new_of_old);
    for (auto& w : mWallPending) w.renumber(new_of_old);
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
    if constexpr (cHasAdhesion) reach_bounds(inP.max_radius());
    Box limit = container_box(inWalls, 2.0 * inP.max_radius() + extra);
    mGrid.build(pos, 2.0 * inP.max_radius() + extra, limit, inThreads);
    mGrid.half_list(pos, rad, extra, inThreads, mOffsets, mNbr);
    if constexpr (cHasState) {
      mState.assign(mNbr.size(), State{});
      mPending.move_into(mOffsets, mNbr, mState);
    }
    mPending.clear();
    mBlocks.build(mOffsets, mNbr, inP.size(), inThreads);
    // Wall lists: particles within reach of each wall, ascending index.
    mWalls.resize(inWalls.size());
    mWallPending.resize(inWalls.size());
    for (std::size_t w = 0; w < inWalls.size(); ++w) {
      WallList& list = mWalls[w];
      particles_near_wall(inWalls[w], pos, rad, extra, list.particles);
      if constexpr (cHasState) {
        list.states.assign(list.particles.size(), State{});
        mWallPending[w].move_into(list.particles, list.states);
      }
      mWallPending[w].clear();
    }
  }

  /// The range of each material pair at the largest R* of the bed (R* <= r_max for a pair and for
  /// a wall): the candidate test then needs no cube root (JKR's range grows as R*^{1/3}; glibc's
  /// cbrt per listed pair was a sixth of a JKR bed's run time). Bit for bit the same forces: a pair
  /// inside this bound but beyond its own range is handed to the law, which finds no contact
  /// (JKR: unbonded, or bonded beyond xi_c; van der Waals: beyond the cut-off), resets the
  /// history and adds nothing, as the exact test would have.
  void reach_bounds(double inMaxRadius) {
    mPairRange.clear();
    mWallRange.clear();
    for (const auto& p : mPairParams) mPairRange.push_back(Law::range_m(p, inMaxRadius));
    for (const auto& p : mWallParams) mWallRange.push_back(Law::range_m(p, inMaxRadius));
  }

  ForceStats compute(ParticleStore& ioP, std::span<const WallRuntime> inWalls, const Vec3& inGravity, double inDt,
                     int inThreads) override {
    return compute_forces(ioP, inWalls, inGravity, inDt, inThreads);
  }

  // The pair loop, compiled once per instruction set and picked at run time (kernel_isa.hpp:
  // GCC function multiversioning; a virtual function cannot be cloned, so compute() forwards).
  RIGTWIN_KERNEL_CLONES
  ForceStats compute_forces(ParticleStore& ioP, std::span<const WallRuntime> inWalls, const Vec3& inGravity,
                            double inDt, int inThreads) {
    const std::size_t nblocks = mBlocks.blocks();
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
      if constexpr (cHasAdhesion) reach += mPairRange[type[i] * mTypes + type[j]];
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
      if constexpr (cHasAdhesion) reach += mWallRange[type[i] * mWallMaterials + wall.material];
      if (!(dist < reach)) {
        if constexpr (cHasState) {
          if (s.live()) s.reset();
        }
        return false;
      }
      contact::PairGeometry g;
      wall_geometry(g, dist, nrm, vel[i], omg[i], wall.velocity_m_s, ri, mass[i], invi[i], inDt);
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
      for (std::size_t i = mBlocks.begin(b); i < mBlocks.end(b); ++i) {
        const std::uint32_t split = mBlocks.split_of(mOffsets, i);
        for (std::uint32_t k = split; k < mOffsets[i + 1]; ++k) {
          const std::uint32_t slot = mBlocks.slot_of(i, k, split);
          typename Law::Result res;
          if (eval_pair(i, mNbr[k], state_ref(k, dummy), res, ioRatio)) {
            ++ioContacts;
            mBlocks.set(slot, {res.force_i, res.torque_i, res.torque_j});
          } else {
            mBlocks.clear(slot);
          }
        }
      }
    };
    // m g + the earlier blocks' slots (ascending i) for every particle of [lo, hi).
    auto init_block = [&](std::size_t lo, std::size_t hi) { mBlocks.start_forces(lo, hi, mass, inGravity, force, torque); };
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
      const std::size_t lo = mBlocks.begin(b), hi = mBlocks.end(b);
      init_block(lo, hi);
      State dummy{};
      for (std::size_t i = lo; i < hi; ++i) {
        Vec3 fi = force[i], ti = torque[i];
        const std::uint32_t split = mBlocks.split_of(mOffsets, i);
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
        mBlocks.add_own_slots(i, fi, ti);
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
      const std::size_t lo = mBlocks.begin(b), hi = mBlocks.end(b);
      mBlocks.clear_slots(lo, hi);
      for (std::size_t i = lo; i < hi;) {
        batch.clear();
        for (; i < hi && batch.size() < PairBatch<Law>::cFlush; ++i) {
          if (!mBlocks.has_slots(i)) continue;
          batch.collect(static_cast<std::uint32_t>(i), mBlocks.split_of(mOffsets, i), mOffsets[i + 1], mNbr, in, states);
        }
        batch.evaluate(in, params, states, inDt);
        for (std::size_t c = 0; c < batch.size(); ++c) {
          if (!take(batch, c, ioContacts, ioRatio)) continue;
          const std::uint32_t p = batch.i(c);
          mBlocks.set(mBlocks.slot_of(p, batch.k(c), mBlocks.split_of(mOffsets, p)),
                      {batch.force_i(c), batch.torque_i(c), batch.torque_j(c)});
        }
      }
    };
    auto phase_b_batched = [&](auto& ioBatches, std::size_t b, std::size_t& ioContacts, std::size_t& ioWallContacts,
                               double& ioRatio) {
      auto& batch = ioBatches[b];
      const std::size_t lo = mBlocks.begin(b), hi = mBlocks.end(b);
      init_block(lo, hi);
      for (std::size_t i = lo; i < hi;) {
        batch.clear();
        const std::size_t first = i;
        for (; i < hi && batch.size() < PairBatch<Law>::cFlush; ++i) {
          batch.collect(static_cast<std::uint32_t>(i), mOffsets[i], mBlocks.split_of(mOffsets, i), mNbr, in, states);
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
          mBlocks.add_own_slots(p, fi, ti);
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
          s.save(r);
          out.push_back(r);
        }
      }
      for (std::size_t w = 0; w < mWalls.size(); ++w) {
        for (std::size_t e = 0; e < mWalls[w].particles.size(); ++e) {
          if (!mWalls[w].states[e].live()) continue;
          ContactRecord r;
          r.id_i = ids[mWalls[w].particles[e]];
          r.wall = static_cast<std::int32_t>(w);
          mWalls[w].states[e].save(r);
          out.push_back(r);
        }
      }
      sort_records(out);
    }
    (void)inP;
    return out;
  }

  void restore(const ParticleStore& inP, const std::vector<ContactRecord>& inRecords) override {
    mPending.clear();
    for (auto& w : mWallPending) w.clear();
    if constexpr (cHasState) {
      for (const ResolvedRecord& c : resolve_records(inP.ids(), inRecords)) {
        State s{};
        s.load(inRecords[c.record]);
        if (c.wall >= 0) {
          const auto w = static_cast<std::size_t>(c.wall);
          if (w >= mWallPending.size()) mWallPending.resize(w + 1);
          mWallPending[w].push(c.i, s);
          continue;
        }
        if (c.swapped) s.flip();
        mPending.push(c.i, c.j, s);
      }
      mPending.sort();
      for (auto& w : mWallPending) w.sort();
    }
    mRestored = true;
    mOffsets.clear();
    mNbr.clear();
    mState.clear();
    for (auto& w : mWalls) w = {};
  }

  std::size_t memory_bytes() const override {
    std::size_t b = (mOffsets.capacity() + mNbr.capacity()) * sizeof(std::uint32_t) + mBlocks.memory_bytes();
    if constexpr (cHasState) b += mState.capacity() * sizeof(State);
    for (const auto& w : mWalls) b += w.particles.capacity() * sizeof(std::uint32_t) + w.states.capacity() * sizeof(State);
    for (const auto& batch : mBatches) b += batch.memory_bytes();
    return b + mGrid.memory_bytes();
  }

 private:
  struct WallList {
    std::vector<std::uint32_t> particles;
    std::vector<State> states;
  };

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

  /// Moves the live history of the current lists into the pending lists (sorted by (i, j): the
  /// lists are in that order).
  void collect_pending() {
    if (mRestored) {  // a checkpoint's history waits for the first rebuild
      mRestored = false;
      return;
    }
    mPending.clear();
    if constexpr (cHasState) {
      for (std::size_t i = 0; i + 1 < mOffsets.size(); ++i) {
        for (std::uint32_t k = mOffsets[i]; k < mOffsets[i + 1]; ++k) {
          if (mState[k].live()) mPending.push(static_cast<std::uint32_t>(i), mNbr[k], mState[k]);
        }
      }
      mWallPending.resize(mWalls.size());
      for (std::size_t w = 0; w < mWalls.size(); ++w) {
        mWallPending[w].clear();
        for (std::size_t e = 0; e < mWalls[w].particles.size(); ++e) {
          if (mWalls[w].states[e].live()) mWallPending[w].push(mWalls[w].particles[e], mWalls[w].states[e]);
        }
      }
    }
  }

  std::size_t mTypes = 1, mWallMaterials = 1;
  std::vector<Params> mPairParams, mWallParams;
  std::vector<double> mPairRange, mWallRange;  // reach_bounds
  CellGrid mGrid;
  std::vector<std::uint32_t> mOffsets, mNbr;
  std::vector<State> mState;
  PairBlocks mBlocks;  // the threads' blocks and slots (see the top of this file)
  std::vector<WallList> mWalls;
  std::vector<PairBatch<Law>> mBatches;  // one per block (pair_batch.hpp); unused with adhesion
  PendingPairs<State> mPending;
  std::vector<PendingWall<State>> mWallPending;
  bool mRestored = false;
};

}  // namespace rigtwin::sim::detail
