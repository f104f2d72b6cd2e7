// Byte stream -> lines -> the CSV or fixed-width parser.
#include "rigtwin/daq/line_decoder.hpp"

#include <fmt/format.h>

#include "rigtwin/model/error.hpp"

namespace rigtwin::daq {

bool LineDecoder::is_decoder_key(std::string_view inKey) noexcept {
  return inKey == "format" || is_fixed_width_key(inKey);
}

LineDecoder LineDecoder::from_uri(const SourceUri& inUri) {
  const std::string format = inUri.get_or("format", "csv");
  if (format == "csv") {
    for (const auto& [k, v] : inUri.query) {
      if (is_fixed_width_key(k)) {
        throw InputError(inUri.where(k), fmt::format("'{}' applies to format=fixed only", k));
      }
    }
    return LineDecoder(LogLineParser(inUri.text));
  }
  if (format == "fixed") {
    std::vector<std::pair<std::string, std::string>> items;
    for (const auto& kv : inUri.query) {
      if (is_fixed_width_key(kv.first)) items.push_back(kv);
    }
    return LineDecoder(FixedWidthParser(parse_fixed_width_spec(items, inUri.text)));
  }
  throw InputError(inUri.where("format"), fmt::format("expected csv or fixed, got '{}'", format));
}

void LineDecoder::feed_line(std::string_view inLine, ReadBatch& out) {
  const std::size_t rows_before = out.samples.rows();
  std::visit([&](auto& p) { p.feed(inLine, out); }, mParser);
  if (out.samples.rows() > rows_before) mLastTick = out.samples.ticks.back();
}

void LineDecoder::feed_bytes(std::string_view inBytes, ReadBatch& out) {
  while (!inBytes.empty()) {
    const auto nl = inBytes.find('\n');
    if (nl == std::string_view::npos) {
      mPartial.append(inBytes);
      if (mPartial.size() > kMaxLineLength) {  // no newline in sight: quarantine and resync
        feed_line(mPartial, out);
        mPartial.clear();
      }
      return;
    }
    if (mPartial.empty()) {
      feed_line(inBytes.substr(0, nl), out);
    } else {
      mPartial.append(inBytes.substr(0, nl));
      feed_line(mPartial, out);
      mPartial.clear();
    }
    inBytes.remove_prefix(nl + 1);
  }
}

void LineDecoder::connection_lost(ReadBatch& out) {
  if (!mPartial.empty()) {
    const std::int64_t line = line_number() + 1;
    out.errors.push_back({line, mPartial, "line cut off when the connection dropped"});
    // Count the cut line so later line numbers stay true to the stream.
    std::visit([&](auto& p) {
      ReadBatch discard;
      p.feed(std::string_view{}, discard);
    }, mParser);
    mPartial.clear();
  }
  std::visit([](auto& p) { p.note_reconnect(); }, mParser);
}

void LineDecoder::finish(ReadBatch& out) {
  if (!mPartial.empty()) {
    feed_line(mPartial, out);
    mPartial.clear();
  }
  std::visit([&](auto& p) { p.finish(out); }, mParser);
}

std::vector<Channel> LineDecoder::channels() const {
  return std::visit([](const auto& p) { return p.channels(); }, mParser);
}

LogMetadata LineDecoder::metadata() const {
  if (const auto* csv = std::get_if<LogLineParser>(&mParser)) return csv->metadata();
  LogMetadata m;
  m.set("sample_rate_hz", fmt::format("{}", std::get<FixedWidthParser>(mParser).spec().sample_rate_hz));
  return m;
}

double LineDecoder::tick_resolution_s() const {
  if (const auto* csv = std::get_if<LogLineParser>(&mParser)) return csv->tick_resolution_s();
  return std::get<FixedWidthParser>(mParser).spec().tick_resolution_s;
}

std::int64_t LineDecoder::line_number() const {
  return std::visit([](const auto& p) { return p.line_number(); }, mParser);
}

}  // namespace rigtwin::daq
