#pragma once
// The twin's errors in domain terms ("experiment 3 has no complete sensor run"), each naming what
// it is about (the experiment, the powder, the base scene ...). The library knows no command
// line: a command maps the subject onto its own flag (app/src/twin_cli.hpp), so `twin run` says
// `--experiment: ...` while `demo` says `experiment: ...`.
#include <string>

#include "rigtwin/model/error.hpp"

namespace rigtwin::twin {

enum class Subject {
  experiment,  ///< the stored experiment (its phases, its sensor run)
  vibration,   ///< the motion the twin is driven with
  powder,      ///< the powder's material or size distribution
  container,   ///< the container's geometry
  base_scene,  ///< the base scene given in place of the catalogue's material
  bed_size,    ///< the scaled bed holds more particles than allowed
  fill,        ///< the bed before vibration (height, density)
  stop_rule,   ///< the vibration's cap against the stop rule's window
  replicas,    ///< the number of independent beds of a prediction
  duration,    ///< the experiment's vibration duration the prediction extrapolates to
  drive,       ///< the measured displacement the series drive replays (its channels, gaps, length)
};

[[nodiscard]] const char* to_string(Subject inSubject) noexcept;

class TwinError : public InputError {
 public:
  TwinError(Subject inSubject, const std::string& inMessage)
      : InputError(to_string(inSubject), inMessage), mSubject(inSubject), mMessage(inMessage) {}
  [[nodiscard]] Subject subject() const noexcept { return mSubject; }
  /// The message without the subject prefix.
  [[nodiscard]] const std::string& message() const noexcept { return mMessage; }

 private:
  Subject mSubject;
  std::string mMessage;
};

}  // namespace rigtwin::twin
