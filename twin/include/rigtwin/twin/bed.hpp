#pragma once
// The settled bed shared by every twin run of a powder in a container ("settle once"): planned
// from the stored experiments (or an explicit fill), settled by one DEM run whose checkpoint is
// recorded in settled_beds with the file's hash, and reused while that file is there unchanged.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rigtwin/db/experiments.hpp"
#include "rigtwin/db/sqlite.hpp"
#include "rigtwin/twin/context.hpp"
#include "rigtwin/twin/scene.hpp"

namespace rigtwin::twin {

struct SettledBedHandle {
  TwinBed bed;
  std::string checkpoint_path;  ///< relative to TwinContext::base_dir
  std::int64_t settle_simulation_id = 0;
  bool reused = false;
  double wall_s = 0.0;
};

/// The bed before vibration given explicitly: fill height (m) and Eq. 8 packing density.
struct BedFill {
  double height_m = 0.0;
  double packing_density = 0.0;
};

/// Plans the shared bed: the powder poured to the mean bed height and Eq. 8 density before
/// vibration of the stored experiments of that powder in that container, fixed when the bed is
/// first settled (later runs re-plan from the stored values, so adding experiments does not
/// change it). `fill` overrides the experiments and makes a bed of its own. Throws
/// TwinError(fill) when no experiment gives the bed and no `fill` is given, and what
/// plan_twin_bed throws when the bed does not fit.
[[nodiscard]] TwinBed plan_shared_bed(db::Connection& ioDb, const TwinContext& inCtx, const db::Powder& inPowder,
                                      const db::Container& inContainer, const TwinOptions& inOptions,
                                      std::optional<BedFill> inFill = std::nullopt);

/// Finds the stored settled bed for this plan (its checkpoint file present with the recorded
/// hash) or settles it now and records the settle run and the bed in one transaction.
[[nodiscard]] SettledBedHandle ensure_settled_bed(db::Connection& ioDb, const TwinContext& inCtx,
                                                  const db::Powder& inPowder, const db::Container& inContainer,
                                                  const TwinBed& inBed, const TwinOptions& inOptions);

/// ensure_settled_bed for one plan under several options (a prediction's replicas, each its own
/// insertion seed): the stored ones found first, the others settled `jobs` at a time in threads
/// (the database is used only before and after), then recorded in order. Every settle that
/// finished is recorded before the first failure is rethrown.
[[nodiscard]] std::vector<SettledBedHandle> ensure_settled_beds(db::Connection& ioDb, const TwinContext& inCtx,
                                                                const db::Powder& inPowder,
                                                                const db::Container& inContainer, const TwinBed& inBed,
                                                                const std::vector<TwinOptions>& inOptions, int inJobs);

/// One bed of ensure_settled_beds' general form: a plan under its options (pointers: the caller
/// keeps them alive for the call).
struct BedRequest {
  const db::Powder* powder = nullptr;
  const db::Container* container = nullptr;
  const TwinBed* bed = nullptr;
  TwinOptions options;
};
/// ensure_settled_beds for beds of several plans at once (a calibration's design points, each
/// its contact parameters, for several experiments); a bed asked for twice is settled once.
/// Handles in the order of `requests`.
[[nodiscard]] std::vector<SettledBedHandle> ensure_settled_beds(db::Connection& ioDb, const TwinContext& inCtx,
                                                                const std::vector<BedRequest>& inRequests, int inJobs);

}  // namespace rigtwin::twin
