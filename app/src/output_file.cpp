// See output_file.hpp.
#include "output_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <system_error>

#include "rigtwin/model/error.hpp"

namespace rigtwin::app {

OutputFile::OutputFile(std::string target, bool force, std::string flag)
    : mTarget(std::move(target)), mFlag(std::move(flag)) {
  if (mTarget.empty()) throw InputError(mFlag, "expected a file name");
  std::error_code ec;
  const auto st = std::filesystem::status(mTarget, ec);
  if (std::filesystem::is_directory(st)) throw InputError(mFlag, fmt::format("'{}' is a folder, expected a file name", mTarget.string()));
  if (std::filesystem::exists(st) && !force) {
    throw InputError(mFlag, fmt::format("'{}' exists; give --force to overwrite it", mTarget.string()));
  }
  const auto folder = mTarget.parent_path();
  if (!folder.empty() && !std::filesystem::is_directory(folder, ec)) {
    throw InputError(mFlag, fmt::format("cannot write '{}': folder '{}' does not exist", mTarget.string(), folder.string()));
  }
  mTemp = mTarget;
  mTemp += fmt::format(".part-{}", ::getpid());
}

OutputFile::~OutputFile() {
  if (mCommitted) return;
  std::error_code ec;
  std::filesystem::remove(mTemp, ec);  // nothing to do when it was never created
}

void OutputFile::commit() {
  std::error_code ec;
  std::filesystem::rename(mTemp, mTarget, ec);
  if (ec) throw InputError(mFlag, fmt::format("cannot write '{}': {}", mTarget.string(), ec.message()));
  mCommitted = true;
}

}  // namespace rigtwin::app
