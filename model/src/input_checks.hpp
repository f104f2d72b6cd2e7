#pragma once
// Private helpers for model/: validation that throws rigtwin::InputError naming the field, and a
// short number format for the messages.
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

#include "rigtwin/model/error.hpp"

namespace rigtwin::model::detail {

inline std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

inline double require_positive(double value, std::string_view field) {
  if (!std::isfinite(value) || !(value > 0.0)) {
    throw InputError(std::string(field), "expected a finite number > 0, got " + format_number(value));
  }
  return value;
}

inline double require_non_negative(double value, std::string_view field) {
  if (!std::isfinite(value) || value < 0.0) {
    throw InputError(std::string(field), "expected a finite number >= 0, got " + format_number(value));
  }
  return value;
}

inline double require_finite(double value, std::string_view field) {
  if (!std::isfinite(value)) {
    throw InputError(std::string(field), "expected a finite number, got " + format_number(value));
  }
  return value;
}

inline std::string indexed(std::string_view field, std::size_t i) {
  return std::string(field) + "[" + std::to_string(i) + "]";
}

}  // namespace rigtwin::model::detail
