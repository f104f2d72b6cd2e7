#pragma once
// A displacement channel: one axis of one table, as in the seed paper's Section 2.3 (sensors on
// each of the three tables, in x, y and z). Named "top.x"; its CSV column is "top.x_mm".
#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "rigtwin/model/kinematics.hpp"

namespace rigtwin::daq {

struct Channel {
  model::Table table = model::Table::top;
  model::Axis axis = model::Axis::x;

  /// 0..8, table-major (top.x, top.y, top.z, middle.x, ...): a stable index for arrays.
  [[nodiscard]] constexpr int index() const noexcept {
    return static_cast<int>(table) * 3 + static_cast<int>(axis);
  }
  [[nodiscard]] std::string name() const;        ///< "top.x"
  [[nodiscard]] std::string csv_column() const;  ///< "top.x_mm"
  friend constexpr bool operator==(const Channel&, const Channel&) = default;
};

inline constexpr int kChannelCount = 9;

/// All nine channels in index order.
[[nodiscard]] std::array<Channel, kChannelCount> all_channels() noexcept;
[[nodiscard]] Channel channel_from_index(int index) noexcept;  ///< index in [0, 9)

/// "top.x" -> Channel; std::nullopt for anything else.
[[nodiscard]] std::optional<Channel> parse_channel(std::string_view name) noexcept;
/// "top.x_mm" -> Channel; std::nullopt for anything else (also for a missing "_mm").
[[nodiscard]] std::optional<Channel> parse_csv_column(std::string_view column) noexcept;

}  // namespace rigtwin::daq
