// Writer for the CSV displacement format (docs/daq-format.md).
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <ostream>
#include <stdexcept>

#include <fmt/format.h>

#include "rigtwin/daq/decimal_unit.hpp"
#include "rigtwin/daq/log_format.hpp"

namespace rigtwin::daq {
namespace {

/// k if inResolution_s == 10^-k (k = 0..9), else -1.
int decimal_places(double inResolution_s) {
  double scale = 1.0;
  for (int k = 0; k <= 9; ++k, scale *= 10.0) {
    if (std::abs(inResolution_s * scale - 1.0) < 1e-9) return k;
  }
  return -1;
}

void append_double(std::string& out, double value, int significant) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, significant);
  (void)ec;
  out.append(buf, ptr);
}

}  // namespace

LogWriter::LogWriter(std::ostream& out, std::vector<Channel> inChannels, double inTickResolution_s)
    : mOut(out), mChannels(std::move(inChannels)), mResolution_s(inTickResolution_s),
      mDecimals(decimal_places(inTickResolution_s)) {
  if (mChannels.empty()) throw std::invalid_argument("LogWriter: no channels");
}

std::string LogWriter::format_time(std::int64_t inTick, double inResolution_s) {
  const int k = decimal_places(inResolution_s);
  if (k < 0) {
    std::string s;
    append_double(s, static_cast<double>(inTick) * inResolution_s, 15);
    return s;
  }
  std::int64_t scale = 1;
  for (int i = 0; i < k; ++i) scale *= 10;
  const bool negative = inTick < 0;
  const auto magnitude = static_cast<std::uint64_t>(negative ? -inTick : inTick);
  const auto whole = magnitude / static_cast<std::uint64_t>(scale);
  const auto frac = magnitude % static_cast<std::uint64_t>(scale);
  if (k == 0) return fmt::format("{}{}", negative ? "-" : "", whole);
  return fmt::format("{}{}.{:0{}}", negative ? "-" : "", whole, frac, k);
}

void LogWriter::write_metadata(const LogMetadata& inMetadata) {
  if (mHeaderWritten) throw std::logic_error("LogWriter: metadata after the header");
  for (const auto& [key, value] : inMetadata.entries) mOut << "# " << key << ": " << value << '\n';
}

void LogWriter::write_header() {
  if (mHeaderWritten) return;
  mOut << "time_s";
  for (const auto& c : mChannels) mOut << ',' << c.csv_column();
  mOut << '\n';
  mHeaderWritten = true;
}

void LogWriter::write_row(std::int64_t inTick, const double* inValues_m) {
  if (!mHeaderWritten) write_header();
  mLine.clear();
  mLine += format_time(inTick, mResolution_s);
  for (std::size_t c = 0; c < mChannels.size(); ++c) {
    mLine += ',';
    // SI -> the column's unit (m -> mm, fraction -> percent) as the shortest text the parser reads
    // back to the same bits (NaN: empty field)
    append_decimal_in_unit(mLine, inValues_m[c], mChannels[c].log_unit_exponent());
  }
  mLine += '\n';
  mOut << mLine;
  ++mRows;
}

void LogWriter::write_block(const SampleBlock& inBlock) {
  if (inBlock.rows() == 0) return;
  if (inBlock.channels != mChannels) throw std::invalid_argument("LogWriter: block channels differ from the header");
  for (std::size_t r = 0; r < inBlock.rows(); ++r) {
    write_row(inBlock.ticks[r], inBlock.values_m.data() + r * inBlock.width());
  }
}

}  // namespace rigtwin::daq
