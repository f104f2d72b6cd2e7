#pragma once
// What every twin step needs besides the database connection: where its files live and which
// code made them. Passed by value from the command (no file name re-opened per step, no macro of
// the executable: the command computes the code version once).
#include <filesystem>
#include <string>

namespace rigtwin::twin {

struct TwinContext {
  /// The database's folder: checkpoint paths and output folders are stored relative to it, so a
  /// project folder can be moved whole.
  std::filesystem::path base_dir;
  /// "0.1.0+g<commit>": part of every run's content hash, so a stored run is reused only by the
  /// code that made it.
  std::string code_version;
  /// OpenMP threads of one DEM run (a batch runs several runs at once instead, one thread each).
  int threads = 1;
};

}  // namespace rigtwin::twin
