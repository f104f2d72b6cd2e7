#pragma once
// What every stored twin simulation carries (private to twin/): identity, scene, code, numerics,
// physics terms, bed scaling, results with their units, outputs. Shared by the settle run
// (bed.cpp) and the vibration runs (run.cpp).
#include <filesystem>
#include <limits>
#include <string>

#include "rigtwin/db/simulations.hpp"
#include "rigtwin/sim/build.hpp"
#include "rigtwin/twin/context.hpp"
#include "rigtwin/twin/scene.hpp"

namespace rigtwin::twin::detail {

inline constexpr double cNaN = std::numeric_limits<double>::quiet_NaN();

/// `inPath` relative to `inBase`, with forward slashes (stored paths).
[[nodiscard]] std::string relative_path(const std::filesystem::path& inPath, const std::filesystem::path& inBase);

[[nodiscard]] db::SimulationRecord run_record(db::SimulationKind inKind, const std::string& inHash,
                                              const std::string& inSceneText, const TwinContext& inCtx,
                                              const TwinOptions& inOptions, const sim::RunReport& inReport,
                                              const TwinBed& inBed, const std::filesystem::path& inOutDir);

}  // namespace rigtwin::twin::detail
