#pragma once
// Source URIs: "scheme:target?key=value&key=value", e.g.
//   serial:/dev/ttyUSB0?baud=115200&parity=none   tcp:127.0.0.1:5020   replay:run.csv?speed=max
//   virtual:?fx=30&ax_mm=0.5
// Values may be %XX-encoded. Unknown keys are errors, so a typo never silently falls back.
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rigtwin::daq {

struct SourceUri {
  std::string text;    ///< the URI as given, for messages
  std::string scheme;  ///< "serial", "tcp", "replay", "virtual"
  std::string target;  ///< device path, host:port or file; may be empty
  std::vector<std::pair<std::string, std::string>> query;

  [[nodiscard]] std::optional<std::string> get(std::string_view key) const;
  [[nodiscard]] std::string get_or(std::string_view key, std::string_view fallback) const;
  /// A finite number; throws rigtwin::InputError("<scheme>:?<key>", ...) if not.
  [[nodiscard]] double number(std::string_view key, double fallback) const;
  [[nodiscard]] std::optional<double> number(std::string_view key) const;
  /// Throws InputError naming the first key not in `known`.
  void require_known(std::initializer_list<std::string_view> known) const;
  /// Where-string for errors about `key`, e.g. "virtual:?fx".
  [[nodiscard]] std::string where(std::string_view key) const;
};

/// Splits a URI; throws rigtwin::InputError("--source", ...) without a scheme.
[[nodiscard]] SourceUri parse_source_uri(std::string_view uri);
/// Parses "a=1&b=2" (also ';' as separator) into pairs; %XX decoded.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> parse_query(std::string_view query,
                                                                           std::string_view where);

}  // namespace rigtwin::daq
