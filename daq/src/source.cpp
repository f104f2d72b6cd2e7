// open_source(uri): the scheme picks the source.
#include "rigtwin/daq/source.hpp"

#include <fmt/format.h>

#include "rigtwin/daq/replay_source.hpp"
#include "rigtwin/daq/serial_source.hpp"
#include "rigtwin/daq/tcp_source.hpp"
#include "rigtwin/daq/virtual_rig.hpp"
#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {

std::unique_ptr<SampleSource> open_source(std::string_view uri) {
  SourceUri u = parse_source_uri(uri);
  if (u.scheme == "serial") return std::make_unique<SerialSource>(std::move(u));
  if (u.scheme == "tcp") return std::make_unique<TcpSource>(std::move(u));
  if (u.scheme == "replay") return std::make_unique<ReplaySource>(std::move(u));
  if (u.scheme == "virtual") return std::make_unique<VirtualSource>(std::move(u));
  throw InputError("--source", fmt::format("unknown scheme '{}' in '{}' (expected serial:, tcp:, replay: or virtual:)",
                                           u.scheme, uri));
}

}  // namespace rigtwin::daq
