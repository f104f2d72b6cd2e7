#pragma once
// The rig's channel names, written once: a displacement sensor sits on each of the three tables
// in x, y and z (seed paper Section 2.3), and its channel is "<table>.<axis>", e.g. "top.x"
// (the names of model::to_string). The DAQ's CSV column adds the unit ("top.x_mm",
// daq/channel.hpp); the twin picks the carrying table's channels by this rule.
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::model {

[[nodiscard]] std::string channel_name(Table inTable, Axis inAxis);
/// "top.x" -> (top, x); std::nullopt for anything else.
[[nodiscard]] std::optional<std::pair<Table, Axis>> parse_channel_name(std::string_view inName) noexcept;

}  // namespace rigtwin::model
