#pragma once
// Private to db/: the one place that writes an eccentric calibration and its points (add_rig's
// undated ones, add_eccentric_calibration's dated ones). Inside the caller's transaction; the
// caller has validated the input.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rigtwin/db/rig_records.hpp"

namespace rigtwin::db::detail {

std::int64_t insert_eccentric_calibration(Connection& db, std::int64_t rig_id, char axis,
                                          const std::optional<std::string>& calibrated_on, const std::string& note,
                                          const std::vector<EccentricAxisPoint>& points);

}  // namespace rigtwin::db::detail
