#pragma once
// The absent terms. Their evaluate() returns a constant zero, so once inlined they vanish from
// the compiled kernel: a scene pays nothing for a term it does not use.
#include "rigtwin/sim/contact/geometry.hpp"
#include "rigtwin/sim/contact/pair_material.hpp"

namespace rigtwin::sim::contact {

struct NoTangential {
  static constexpr const char* cName = "none";
  struct Params {};
  using State = NoState;
  static Params make_params(const PairMaterial&) noexcept { return {}; }
  RIGTWIN_FORCE_INLINE static Vec3 evaluate(const Params&, const PairGeometry&, const NormalForce&, double, State&) noexcept { return {}; }
};

struct NoRolling {
  static constexpr const char* cName = "none";
  struct Params {};
  using State = NoState;
  static Params make_params(const PairMaterial&) noexcept { return {}; }
  RIGTWIN_FORCE_INLINE static Vec3 evaluate(const Params&, const PairGeometry&, const NormalForce&, State&) noexcept { return {}; }
};

struct NoAdhesion {
  static constexpr const char* cName = "none";
  struct Params {};
  using State = NoState;
  static Params make_params(const PairMaterial&) noexcept { return {}; }
  RIGTWIN_FORCE_INLINE static AdhesionForce evaluate(const Params&, const PairGeometry&, State&) noexcept { return {}; }
  RIGTWIN_FORCE_INLINE static double range_m(const Params&, double) noexcept { return 0.0; }
};

}  // namespace rigtwin::sim::contact
