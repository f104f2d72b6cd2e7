#pragma once
// The C++20 concepts every contact sub-model satisfies. One category each (normal, tangential,
// rolling, adhesion), after LAMMPS GRANULAR's catalogue and MercuryDPM's compile-time species.
// A law is a small value type: a nested Params (built once per material pair, from the pair's
// mixed material values), a nested State (per-contact history; NoState when it has none), a
// static name, and one static evaluate(). Laws never read each other's fields: the generic loop
// passes the normal law's result to the others explicitly.
#include <concepts>
#include <string_view>

#include "rigtwin/sim/contact/geometry.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::contact {

/// A State saves its history to a checkpoint record and loads it back (contact_record.hpp), so
/// that a restart continues bit for bit; NoState's save and load do nothing.
template <class L>
concept HasParamsAndState = requires(const PairMaterial& m, typename L::State& s, const typename L::State& cs,
                                     ContactRecord& r, const ContactRecord& cr) {
  typename L::Params;
  typename L::State;
  { L::cName } -> std::convertible_to<std::string_view>;
  { L::make_params(m) } -> std::same_as<typename L::Params>;
  { s.live() } -> std::same_as<bool>;
  s.reset();
  cs.save(r);
  s.load(cr);
};

template <class L>
concept NormalLaw = HasParamsAndState<L> &&
    requires(const typename L::Params& p, const PairGeometry& g) {
      { L::evaluate(p, g) } -> std::same_as<NormalForce>;
    };

template <class L>
concept TangentialLaw = HasParamsAndState<L> &&
    requires(const typename L::Params& p, const PairGeometry& g, const NormalForce& fn,
             double load, typename L::State& s) {
      { L::evaluate(p, g, fn, load, s) } -> std::same_as<Vec3>;  // force on i (N)
    };

template <class L>
concept RollingLaw = HasParamsAndState<L> &&
    requires(const typename L::Params& p, const PairGeometry& g, const NormalForce& fn,
             typename L::State& s) {
      { L::evaluate(p, g, fn, s) } -> std::same_as<Vec3>;  // torque on i (N m)
    };

template <class L>
concept AdhesionLaw = HasParamsAndState<L> &&
    requires(const typename L::Params& p, const PairGeometry& g, typename L::State& s) {
      { L::evaluate(p, g, s) } -> std::same_as<AdhesionForce>;
      { L::range_m(p, g.r_eff_m) } -> std::same_as<double>;  // gap beyond touching it reaches
    };

}  // namespace rigtwin::sim::contact
