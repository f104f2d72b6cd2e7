#pragma once
// One exception type for bad input from a user, a file or a device. It names *where* (a CLI
// flag, a scene field, "file:line") and *what was expected*, so the command line can print one
// line and exit with code 2 without losing anything already recorded.
#include <stdexcept>
#include <string>

namespace rigtwin {

class InputError : public std::runtime_error {
 public:
  /// @param where   flag, field or "file:line" the bad value came from, e.g. "--mass-g"
  /// @param message what was wrong and what was expected, e.g. "must be > 0, got -3"
  InputError(std::string where, const std::string& message)
      : std::runtime_error(where + ": " + message), mWhere(std::move(where)) {}
  [[nodiscard]] const std::string& where() const noexcept { return mWhere; }

 private:
  std::string mWhere;
};

}  // namespace rigtwin
