// See error.hpp.
#include "rigtwin/twin/error.hpp"

namespace rigtwin::twin {

const char* to_string(Subject inSubject) noexcept {
  switch (inSubject) {
    case Subject::experiment: return "experiment";
    case Subject::vibration: return "vibration";
    case Subject::powder: return "powder";
    case Subject::container: return "container";
    case Subject::base_scene: return "base scene";
    case Subject::bed_size: return "bed size";
    case Subject::fill: return "fill";
    case Subject::stop_rule: return "stop rule";
    case Subject::replicas: return "replicas";
    case Subject::duration: return "duration";
    case Subject::drive: return "drive";
  }
  return "twin";
}

}  // namespace rigtwin::twin
