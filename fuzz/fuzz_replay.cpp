// Fuzz target: the log reader as `replay:` uses it — the input is written to a real file and read
// back through open_source("replay:FILE?speed=max&block_rows=N") to the end.
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>

#include "fuzz_common.hpp"
#include "rigtwin/daq/source.hpp"

using namespace rigtwin;

namespace {

const std::string& scratch_file() {
  static const std::string path = [] {
    char tpl[] = "/tmp/rigtwin-fuzz-replay-XXXXXX";
    const int fd = ::mkstemp(tpl);
    if (fd >= 0) ::close(fd);
    return std::string(tpl);
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& file = scratch_file();
  const int fd = ::open(file.c_str(), O_WRONLY | O_TRUNC);
  if (fd < 0) std::abort();
  for (std::size_t off = 0; off < size;) {
    const auto n = ::write(fd, data + off, size - off);
    if (n <= 0) std::abort();
    off += static_cast<std::size_t>(n);
  }
  ::close(fd);
  const std::size_t block_rows = 1 + (size > 0 ? data[size - 1] % 17 : 0);
  fuzz::expect_only_input_errors([&] {
    auto source = daq::open_source("replay:" + file + "?speed=max&block_rows=" + std::to_string(block_rows));
    source->start();
    std::size_t rows = 0;
    for (int i = 0; i < 100000; ++i) {
      const auto batch = source->read(std::chrono::milliseconds(0));
      rows += batch.samples.rows();
      if (batch.samples.values_m.size() != batch.samples.rows() * batch.samples.width()) std::abort();
      if (batch.finished) return;
    }
    std::abort();  // a finite file must finish
  });
  return 0;
}
