#pragma once
// Private text helpers shared by the file readers and writers of sim/ (data files, dumps,
// scenes, CSV series): whitespace splitting, strict number parsing, whole-file reads and
// write-to-temporary-then-rename, so that no reader accepts "1.5abc" and no writer leaves a
// half-written file behind.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace rigtwin::sim::detail {

/// Splits on spaces and tabs; no empty tokens.
[[nodiscard]] std::vector<std::string_view> split_ws(std::string_view line);
/// Whole token must be a finite number (from_chars, locale independent).
[[nodiscard]] bool to_double(std::string_view tok, double& out) noexcept;
[[nodiscard]] bool to_int64(std::string_view tok, std::int64_t& out) noexcept;
/// Reads a whole file; throws InputError(path, "cannot open ...").
[[nodiscard]] std::string slurp(const std::filesystem::path& path);
/// Writes `content` to path + ".tmp-<pid>" and renames it onto `path`; throws
/// InputError(path, ...) when the folder is missing or not writable.
void write_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace rigtwin::sim::detail
