#pragma once
// One contact species composed at compile time from a normal, a tangential, a rolling and an
// adhesion law (MercuryDPM's Species<Normal, Friction, Adhesion>). The generic force loop is
// instantiated once per composition; absent terms are the no_term.hpp laws and compile away.
//
// Force on i: F_i = -F_n n + F_t, torques T_i = R_i n x F_t + M_r, T_j = R_j n x F_t - M_r
// (Eq. 9-10; lever arms are the radii, as LIGGGHTS). The pair is evaluated once; j gets -F_i.
#include <cmath>
#include <type_traits>

#include "rigtwin/sim/contact/concepts.hpp"
#include "rigtwin/sim/contact/geometry.hpp"
#include "rigtwin/sim/contact/no_term.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::contact {

/// Distinct empty slot types, so that several absent states take no space together.
template <int K>
struct EmptySlot {
  [[nodiscard]] constexpr bool live() const noexcept { return false; }
  constexpr void reset() noexcept {}
  constexpr void save(ContactRecord&) const noexcept {}
  constexpr void load(const ContactRecord&) noexcept {}
};
template <class S, int K>
using StateSlot = std::conditional_t<std::is_same_v<S, NoState>, EmptySlot<K>, S>;

/// The law's own state type from a slot (a shared dummy for stateless laws).
template <class S, class Slot>
constexpr S& state_of(Slot& ioSlot, NoState& ioDummy) noexcept {
  if constexpr (std::is_same_v<S, NoState>) {
    return ioDummy;
  } else {
    return ioSlot;
  }
}

/// A sub-law that the batched pair loop (pair_batch.hpp) cannot vectorize says so with
/// `static constexpr bool cScalarOnly = true;`; a composition holding one runs the scalar pair
/// loop, which is faster for it than the batched loop run one lane at a time.
template <class L>
inline constexpr bool cScalarOnly = requires { requires L::cScalarOnly; };

template <NormalLaw N, TangentialLaw T, RollingLaw R, AdhesionLaw A>
struct ComposedLaw {
  using Normal = N;
  using Tangential = T;
  using Rolling = R;
  using Adhesion = A;

  struct Params {
    typename N::Params normal;
    typename T::Params tangential;
    typename R::Params rolling;
    typename A::Params adhesion;
  };
  struct State {
    [[no_unique_address]] StateSlot<typename T::State, 0> tangential;
    [[no_unique_address]] StateSlot<typename R::State, 1> rolling;
    [[no_unique_address]] StateSlot<typename A::State, 2> adhesion;
    [[nodiscard]] bool live() const noexcept { return tangential.live() || rolling.live() || adhesion.live(); }
    void reset() noexcept { tangential.reset(); rolling.reset(); adhesion.reset(); }
    /// The same contact seen from the other particle (after i and j swap places in a re-sort).
    void flip() noexcept {
      if constexpr (requires { tangential.flip(); }) tangential.flip();
      if constexpr (requires { rolling.flip(); }) rolling.flip();
    }
    /// Checkpoints: each law writes (reads) its own fields of the record; absent laws none.
    void save(ContactRecord& ioR) const noexcept { tangential.save(ioR); rolling.save(ioR); adhesion.save(ioR); }
    void load(const ContactRecord& inR) noexcept { tangential.load(inR); rolling.load(inR); adhesion.load(inR); }
  };
  /// No per-contact history at all: the kernel then keeps no history array.
  static constexpr bool cHasState = !(std::is_same_v<typename T::State, NoState> &&
                                      std::is_same_v<typename R::State, NoState> &&
                                      std::is_same_v<typename A::State, NoState>);
  static constexpr bool cHasAdhesion = !std::is_same_v<A, NoAdhesion>;
  /// Whether the kernel uses the batched, vectorized pair loop: adhesion acts across a gap with
  /// hysteresis branches, and some laws do not vectorize (cScalarOnly).
  static constexpr bool cBatched = !cHasAdhesion && !cScalarOnly<N> && !cScalarOnly<T> && !cScalarOnly<R>;

  struct Result {
    Vec3 force_i{};
    Vec3 torque_i{};
    Vec3 torque_j{};
    bool active = false;
  };

  static Params make_params(const PairMaterial& inM) noexcept {
    return {N::make_params(inM), T::make_params(inM), R::make_params(inM), A::make_params(inM)};
  }
  /// Gap beyond touching over which the pair still interacts (m).
  RIGTWIN_FORCE_INLINE static double range_m(const Params& inP, double inReff) noexcept { return A::range_m(inP.adhesion, inReff); }

  [[nodiscard]] RIGTWIN_FORCE_INLINE static Result evaluate(const Params& inP, const PairGeometry& inG, State& ioS) noexcept {
    NoState dummy;
    const AdhesionForce adh = A::evaluate(inP.adhesion, inG, state_of<typename A::State>(ioS.adhesion, dummy));
    if (!(inG.overlap_m > 0.0)) {
      ioS.tangential.reset();
      ioS.rolling.reset();
      if constexpr (cHasAdhesion) {
        if (adh.active) return {(-adh.normal_n) * inG.n, {}, {}, true};
      }
      return {};
    }
    return touching(inP, inG, ioS, adh);
  }

  /// The pair when it overlaps (inG.overlap_m > 0), for laws without adhesion: no test and no
  /// branch, so the batched pair loop (pair_batch.hpp) can run it lane-parallel. The caller
  /// handles a pair that turned out not to overlap (it resets the state and drops the result).
  [[nodiscard]] RIGTWIN_FORCE_INLINE static Result evaluate_touching(const Params& inP, const PairGeometry& inG, State& ioS) noexcept
    requires(!cHasAdhesion)
  {
    return touching(inP, inG, ioS, AdhesionForce{});
  }

 private:
  [[nodiscard]] RIGTWIN_FORCE_INLINE static Result touching(const Params& inP, const PairGeometry& inG, State& ioS,
                                                            const AdhesionForce& inAdh) noexcept {
    NoState dummy;
    const NormalForce fn = N::evaluate(inP.normal, inG);
    const double fnormal = fn.total_n + inAdh.normal_n;
    const double load = std::abs(fnormal + inAdh.friction_offset_n);
    const Vec3 ft = T::evaluate(inP.tangential, inG, fn, load, state_of<typename T::State>(ioS.tangential, dummy));
    const Vec3 mr = R::evaluate(inP.rolling, inG, fn, state_of<typename R::State>(ioS.rolling, dummy));
    const Vec3 nxft = cross(inG.n, ft);
    return {ft - fnormal * inG.n, inG.radius_i * nxft + mr, inG.radius_j * nxft - mr, true};
  }
};

}  // namespace rigtwin::sim::contact
