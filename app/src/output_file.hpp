#pragma once
// A file a command writes (`--out`): refused when it exists unless --force, written under a
// temporary name beside it and renamed into place by commit(), so a failure at any point (bad
// input found late, a full disk, an exception) leaves no file and no half-written one behind.
#include <filesystem>
#include <string>

namespace rigtwin::app {

class OutputFile {
 public:
  /// Throws InputError(flag, ...) if `target` exists and !force, is a folder, or its folder is missing.
  OutputFile(std::string target, bool force, std::string flag = "--out");
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile();  ///< removes the temporary unless committed

  /// Where to write: beside the target (same file system, so the rename is atomic), unique per process.
  [[nodiscard]] const std::filesystem::path& temp_path() const noexcept { return mTemp; }
  [[nodiscard]] const std::string& flag() const noexcept { return mFlag; }
  /// Renames the temporary onto the target. Throws InputError(flag, ...) if that fails.
  void commit();

 private:
  std::filesystem::path mTarget, mTemp;
  std::string mFlag;
  bool mCommitted = false;
};

}  // namespace rigtwin::app
