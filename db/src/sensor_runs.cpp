// Sensor-run storage (see sensor_runs.hpp): batched, crash-safe inserts of packed samples.
#include "rigtwin/db/sensor_runs.hpp"

#include "rigtwin/model/channel_name.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include "rigtwin/db/schema.hpp"

#include <unistd.h>
#include "rigtwin/model/error.hpp"

namespace rigtwin::db {

namespace {

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

/// A channel of any kind by the one naming rule (model/channel_name.hpp).
bool valid_channel(std::string_view c) { return model::parse_channel_kind(c).has_value(); }

std::string join_channels(const std::vector<std::string>& channels) {
  std::string s;
  for (const auto& c : channels) {
    if (!s.empty()) s += ',';
    s += c;
  }
  return s;
}

std::vector<std::string> split_channels(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const auto comma = s.find(',', start);
    const auto end = comma == std::string::npos ? s.size() : comma;
    if (end > start) out.push_back(s.substr(start, end - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// Little-endian IEEE-754 doubles regardless of the host (the file must read the same anywhere).
void pack_le(std::span<const double> values, std::vector<unsigned char>& out) {
  out.resize(values.size() * 8);
  unsigned char* p = out.data();
  for (double v : values) {
    auto bits = std::bit_cast<std::uint64_t>(v);
    if constexpr (std::endian::native == std::endian::little) {
      std::memcpy(p, &bits, 8);
    } else {
      for (int b = 0; b < 8; ++b) p[b] = static_cast<unsigned char>(bits >> (8 * b));
    }
    p += 8;
  }
}

void unpack_le(std::span<const unsigned char> bytes, double* out) {
  const std::size_t n = bytes.size() / 8;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t bits = 0;
    if constexpr (std::endian::native == std::endian::little) {
      std::memcpy(&bits, bytes.data() + 8 * i, 8);
    } else {
      for (int b = 0; b < 8; ++b) bits |= std::uint64_t{bytes[8 * i + static_cast<std::size_t>(b)]} << (8 * b);
    }
    out[i] = std::bit_cast<double>(bits);
  }
}

void validate(Connection& db, const SensorRunInfo& info) {
  if (info.channels.empty()) throw InputError("channels", "at least one channel is needed");
  for (std::size_t i = 0; i < info.channels.size(); ++i) {
    const auto& c = info.channels[i];
    if (!valid_channel(c))
      throw InputError("channels[" + std::to_string(i) + "]",
                       "expected <top|middle|bottom>.<x|y|z>[.accel] or <table>.temperature|humidity, got '" + c +
                           "'");
    if (std::find(info.channels.begin(), info.channels.begin() + static_cast<std::ptrdiff_t>(i), c) !=
        info.channels.begin() + static_cast<std::ptrdiff_t>(i))
      throw InputError("channels[" + std::to_string(i) + "]", "duplicate channel '" + c + "'");
  }
  if (!(info.tick_resolution_s > 0.0) || !std::isfinite(info.tick_resolution_s))
    throw InputError("tick_resolution_s", "must be > 0, got " + std::to_string(info.tick_resolution_s));
  Statement json = db.prepare("SELECT json_valid(?)");
  json.bind(1, info.metadata_json);
  json.step();
  if (json.column_int64(0) != 1) throw InputError("metadata_json", "is not valid JSON: " + info.metadata_json);
  if (info.experiment_id) {
    Statement st = db.prepare("SELECT 1 FROM experiments WHERE id = ?");
    st.bind(1, *info.experiment_id);
    if (!st.step())
      throw InputError("--experiment", "experiment " + std::to_string(*info.experiment_id) + " not found");
  }
}

}  // namespace

std::string_view to_string(RunStatus status) noexcept {
  switch (status) {
    case RunStatus::running: return "running";
    case RunStatus::complete: return "complete";
    case RunStatus::aborted: return "aborted";
  }
  return "running";
}

RunStatus run_status_from_string(std::string_view text) {
  if (text == "running") return RunStatus::running;
  if (text == "complete") return RunStatus::complete;
  if (text == "aborted") return RunStatus::aborted;
  throw InputError("status", "expected running|complete|aborted, got '" + std::string(text) + "'");
}

// ---------------------------------------------------------------------------------------------
SensorRunWriter::SensorRunWriter(Connection& db, const SensorRunInfo& info, std::size_t batch_rows,
                                 double max_batch_age_s)
    : mDb(db),
      mChannels(info.channels.size()),
      mBatchRows(std::max<std::size_t>(1, batch_rows)),
      mMaxBatchAge(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(std::max(0.0, max_batch_age_s)))),
      mInsertSample(db, "INSERT INTO sensor_samples (run_id, seq, tick, values_le) VALUES (?, ?, ?, ?)"),
      mInsertQuarantine(db, "INSERT INTO sensor_quarantine (run_id, line_number, raw, reason) VALUES (?, ?, ?, ?)"),
      mInsertEvent(db, "INSERT INTO sensor_events (run_id, tick, kind, detail) VALUES (?, ?, ?, ?)"),
      mTouchRun(db, "UPDATE sensor_runs SET last_commit_at = ? WHERE id = ?") {
  validate(db, info);
  // A committed batch is on the disk, not only in the OS's cache: with synchronous=NORMAL a file
  // system that turns read-only after a disk error (ext4 errors=remount-ro) drops the cached
  // commits, and the recorder would have reported samples as kept that are gone. FULL syncs the
  // WAL at each commit: one fsync per batch (4096 rows or 0.2 s).
  db.exec("PRAGMA synchronous = FULL");
  // The row and the liveness lock appear together: the lock is taken inside the transaction that
  // inserts the row, so no other process ever sees this run 'running' without a live recorder.
  Transaction tx(db);
  Statement st = db.prepare(
      "INSERT INTO sensor_runs (experiment_id, source_uri, channels, tick_resolution_s, status, "
      "started_at, metadata_json, recorder_pid, recorder_host) VALUES (?, ?, ?, ?, 'running', ?, ?, ?, ?)");
  st.bind(1, info.experiment_id)
      .bind(2, info.source_uri)
      .bind(3, join_channels(info.channels))
      .bind(4, info.tick_resolution_s)
      .bind(5, utc_now_iso8601())
      .bind(6, info.metadata_json)
      .bind(7, static_cast<std::int64_t>(::getpid()))
      .bind(8, host_name());
  st.run();
  mRunId = db.last_insert_rowid();
  mLiveness = RunLivenessLock(db.handle(), db.file(), mRunId);
  tx.commit();
  const std::size_t reserve = std::min<std::size_t>(mBatchRows, 1 << 16);
  mTicks.reserve(reserve);
  mValues.reserve(reserve * mChannels);
}

SensorRunWriter::~SensorRunWriter() {
  try {
    flush();
  } catch (const std::exception& e) {
    spdlog::error("sensor run {}: could not commit the last batch: {}", mRunId, e.what());
  }
}

void SensorRunWriter::append(std::int64_t tick, std::span<const double> values_m) {
  if (mFinished) throw std::logic_error("SensorRunWriter::append after finish()");
  if (values_m.size() != mChannels)
    throw std::invalid_argument("SensorRunWriter::append: " + std::to_string(values_m.size()) +
                                " values for " + std::to_string(mChannels) + " channels");
  if (mTicks.empty() && mPendingLines.empty() && mPendingEvents.empty())
    mBatchStart = std::chrono::steady_clock::now();
  mTicks.push_back(tick);
  mValues.insert(mValues.end(), values_m.begin(), values_m.end());
  maybe_flush();
}

void SensorRunWriter::quarantine(std::int64_t line_number, std::string_view raw, std::string_view reason) {
  if (mFinished) throw std::logic_error("SensorRunWriter::quarantine after finish()");
  if (mTicks.empty() && mPendingLines.empty() && mPendingEvents.empty())
    mBatchStart = std::chrono::steady_clock::now();
  mPendingLines.push_back({line_number, std::string(raw), std::string(reason)});
  ++mQuarantined;
  maybe_flush();
}

void SensorRunWriter::event(std::int64_t tick, std::string_view kind, std::string_view detail) {
  if (mFinished) throw std::logic_error("SensorRunWriter::event after finish()");
  if (mTicks.empty() && mPendingLines.empty() && mPendingEvents.empty())
    mBatchStart = std::chrono::steady_clock::now();
  mPendingEvents.push_back({tick, std::string(kind.empty() ? "unknown" : kind), std::string(detail)});
  maybe_flush();
}

void SensorRunWriter::maybe_flush() {
  if (mTicks.size() >= mBatchRows || std::chrono::steady_clock::now() - mBatchStart >= mMaxBatchAge) flush();
}

void SensorRunWriter::flush() {
  if (mTicks.empty() && mPendingLines.empty() && mPendingEvents.empty()) return;
  // One transaction per batch: all of it lands, or (crash, error) none of it. On an error the
  // pending rows stay in memory with their sequence numbers, so a retry is idempotent.
  Transaction tx(mDb);
  std::int64_t seq = static_cast<std::int64_t>(mSamplesWritten / std::max<std::size_t>(1, mChannels));
  for (std::size_t r = 0; r < mTicks.size(); ++r, ++seq) {
    pack_le(std::span<const double>(mValues.data() + r * mChannels, mChannels), mBlob);
    mInsertSample.bind(1, mRunId).bind(2, seq).bind(3, mTicks[r]).bind_blob(4, mBlob);
    mInsertSample.run();
  }
  for (const auto& q : mPendingLines) {
    mInsertQuarantine.bind(1, mRunId).bind(2, q.line_number).bind(3, q.raw).bind(4, q.reason);
    mInsertQuarantine.run();
  }
  for (const auto& e : mPendingEvents) {
    mInsertEvent.bind(1, mRunId).bind(2, e.tick).bind(3, e.kind).bind(4, e.detail);
    mInsertEvent.run();
  }
  mTouchRun.bind(1, utc_now_iso8601()).bind(2, mRunId);
  mTouchRun.run();
  tx.commit();
  mSamplesWritten += mTicks.size() * mChannels;
  mTicks.clear();
  mValues.clear();
  mPendingLines.clear();
  mPendingEvents.clear();
}

void SensorRunWriter::finish(RunStatus status) {
  if (status == RunStatus::running) throw std::invalid_argument("SensorRunWriter::finish(running)");
  if (mFinished) return;
  flush();
  Statement st = mDb.prepare("UPDATE sensor_runs SET status = ?, ended_at = ? WHERE id = ?");
  st.bind(1, to_string(status)).bind(2, utc_now_iso8601()).bind(3, mRunId);
  st.run();
  mFinished = true;
  mLiveness.release();
}

// ---------------------------------------------------------------------------------------------
std::vector<double> SensorRunData::times_s() const {
  std::vector<double> t(ticks.size());
  // Integer ticks x resolution: the stored clock never drifts.
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(ticks[i]) * info.tick_resolution_s;
  return t;
}

std::vector<double> SensorRunData::channel_values_m(std::size_t c) const {
  const std::size_t w = info.channels.size();
  std::vector<double> v(ticks.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = values_m[i * w + c];
  return v;
}

namespace {

/// A run's row, what load_sensor_run and sensor_run_progress both start from, into their fields.
void read_run_header(Connection& db, std::int64_t run_id, SensorRunInfo& info, RunStatus& status,
                     std::uint64_t& quarantined) {
  Statement run = db.prepare(
      "SELECT source_uri, experiment_id, channels, tick_resolution_s, metadata_json, status, "
      "(SELECT count(*) FROM sensor_quarantine WHERE run_id = r.id) FROM sensor_runs r WHERE id = ?");
  run.bind(1, run_id);
  if (!run.step()) throw InputError("--run", "sensor run " + std::to_string(run_id) + " not found");
  info.source_uri = run.column_text(0);
  info.experiment_id = run.column_optional_int64(1);
  info.channels = split_channels(run.column_text(2));
  info.tick_resolution_s = run.column_double(3);
  info.metadata_json = run.column_text(4);
  status = run_status_from_string(run.column_text(5));
  quarantined = static_cast<std::uint64_t>(run.column_int64(6));
}

/// A stored sample's blob holds one little-endian double per channel; anything else is a corrupt file.
void check_sample_size(Connection& db, std::int64_t run_id, std::size_t bytes, std::size_t channels) {
  if (bytes == channels * 8) return;
  throw Error(11 /* SQLITE_CORRUPT */, db.file(),
              db.file() + ": sensor run " + std::to_string(run_id) + " has a sample of " + std::to_string(bytes) +
                  " bytes, expected " + std::to_string(channels * 8));
}

}  // namespace

SensorRunProgress sensor_run_progress(Connection& db, std::int64_t run_id) {
  SensorRunProgress p;
  p.run_id = run_id;
  read_run_header(db, run_id, p.info, p.status, p.quarantined);
  Statement last = db.prepare("SELECT max(seq) FROM sensor_samples WHERE run_id = ?");  // the primary key's end
  last.bind(1, run_id);
  last.step();
  p.last_seq = last.column_optional_int64(0).value_or(-1);
  Statement ev = db.prepare("SELECT kind, count(*) FROM sensor_events WHERE run_id = ? GROUP BY kind");
  ev.bind(1, run_id);
  while (ev.step()) {
    const std::string kind = ev.column_text(0);
    const auto n = static_cast<std::uint64_t>(ev.column_int64(1));
    p.events += n;
    if (kind == "gap" || kind == "dropout") p.gaps += n;
    if (kind == "reconnect") p.reconnects += n;
    if (kind == "backpressure") p.backpressure_events += n;
  }
  return p;
}

std::optional<std::int64_t> newest_sensor_run(Connection& db) {
  Statement st = db.prepare("SELECT max(id) FROM sensor_runs");
  st.step();
  return st.column_optional_int64(0);
}

SensorSampleChunk load_sensor_samples_after(Connection& db, std::int64_t run_id, std::size_t channels,
                                            std::int64_t after_seq, std::size_t max_rows) {
  SensorSampleChunk chunk;
  chunk.last_seq = after_seq;
  // The primary key (run_id, seq) makes this a range scan from where the reader stopped.
  Statement st = db.prepare("SELECT seq, tick, values_le FROM sensor_samples WHERE run_id = ? AND seq > ? "
                            "ORDER BY seq LIMIT ?");
  st.bind(1, run_id).bind(2, after_seq).bind(3, static_cast<std::int64_t>(max_rows));
  while (st.step()) {
    const auto blob = st.column_blob(2);
    check_sample_size(db, run_id, blob.size(), channels);
    chunk.values_m.resize(chunk.values_m.size() + channels);
    unpack_le(blob, chunk.values_m.data() + chunk.values_m.size() - channels);
    chunk.ticks.push_back(st.column_int64(1));
    chunk.last_seq = st.column_int64(0);
  }
  return chunk;
}

SensorRunData load_sensor_run(Connection& db, std::int64_t run_id) {
  SensorRunData data;
  data.run_id = run_id;
  read_run_header(db, run_id, data.info, data.status, data.quarantined);
  const std::size_t nc = data.info.channels.size();

  Statement count = db.prepare("SELECT count(*) FROM sensor_samples WHERE run_id = ?");
  count.bind(1, run_id);
  count.step();
  const auto rows = static_cast<std::size_t>(count.column_int64(0));
  std::vector<std::int64_t> ticks;
  std::vector<double> values;
  ticks.reserve(rows);
  values.resize(rows * nc);
  Statement st = db.prepare("SELECT tick, values_le FROM sensor_samples WHERE run_id = ? ORDER BY seq");
  st.bind(1, run_id);
  while (st.step()) {
    // Rows a recorder committed after the count (the two statements read two WAL snapshots):
    // the run as it was at the count, a whole prefix, not a corrupt file.
    if (ticks.size() >= rows) break;
    const auto blob = st.column_blob(1);
    check_sample_size(db, run_id, blob.size(), nc);
    unpack_le(blob, values.data() + ticks.size() * nc);
    ticks.push_back(st.column_int64(0));
  }
  values.resize(ticks.size() * nc);
  // Samples are stored in arrival order; readers want time order. Stable, so equal ticks keep
  // their arrival order.
  if (std::is_sorted(ticks.begin(), ticks.end())) {
    data.ticks = std::move(ticks);
    data.values_m = std::move(values);
  } else {
    std::vector<std::size_t> order(ticks.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return ticks[a] < ticks[b]; });
    data.ticks.reserve(ticks.size());
    data.values_m.reserve(values.size());
    for (std::size_t i : order) {
      data.ticks.push_back(ticks[i]);
      data.values_m.insert(data.values_m.end(), values.begin() + static_cast<std::ptrdiff_t>(i * nc),
                           values.begin() + static_cast<std::ptrdiff_t>((i + 1) * nc));
    }
  }
  return data;
}

std::vector<SensorRunSummary> list_sensor_runs(Connection& db) {
  Statement st = db.prepare(
      "SELECT id, source_uri, experiment_id, channels, tick_resolution_s, status, started_at, "
      "coalesce(ended_at, ''), "
      "(SELECT count(*) FROM sensor_samples s WHERE s.run_id = r.id), "
      "(SELECT count(*) FROM sensor_quarantine q WHERE q.run_id = r.id), "
      "(SELECT count(*) FROM sensor_events e WHERE e.run_id = r.id) "
      "FROM sensor_runs r ORDER BY id");
  std::vector<SensorRunSummary> out;
  while (st.step()) {
    SensorRunSummary s;
    s.run_id = st.column_int64(0);
    s.source_uri = st.column_text(1);
    s.experiment_id = st.column_optional_int64(2);
    s.channels = split_channels(st.column_text(3));
    s.tick_resolution_s = st.column_double(4);
    s.status = run_status_from_string(st.column_text(5));
    s.started_at = st.column_text(6);
    s.ended_at = st.column_text(7);
    s.tick_count = static_cast<std::uint64_t>(st.column_int64(8));
    s.quarantined = static_cast<std::uint64_t>(st.column_int64(9));
    s.events = static_cast<std::uint64_t>(st.column_int64(10));
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<SensorRunEvent> load_sensor_run_events(Connection& db, std::int64_t run_id) {
  Statement st = db.prepare("SELECT tick, kind, detail FROM sensor_events WHERE run_id = ? ORDER BY id");
  st.bind(1, run_id);
  std::vector<SensorRunEvent> out;
  while (st.step()) out.push_back({st.column_int64(0), st.column_text(1), st.column_text(2)});
  return out;
}

std::vector<QuarantinedLine> load_quarantined_lines(Connection& db, std::int64_t run_id) {
  Statement st = db.prepare(
      "SELECT line_number, raw, reason FROM sensor_quarantine WHERE run_id = ? ORDER BY id");
  st.bind(1, run_id);
  std::vector<QuarantinedLine> out;
  while (st.step()) out.push_back({st.column_int64(0), st.column_text(1), st.column_text(2)});
  return out;
}

std::vector<std::int64_t> running_runs(Connection& db, bool live) {
  Statement st = db.prepare("SELECT id FROM sensor_runs WHERE status = 'running' ORDER BY id");
  std::vector<std::int64_t> out;
  while (st.step()) {
    const std::int64_t id = st.column_int64(0);
    if (run_has_live_recorder(db.handle(), db.file(), id) == live) out.push_back(id);
  }
  return out;
}

int mark_stale_runs_aborted(Connection& db) {
  // Inside the write lock: a recorder creating its run takes its liveness lock before its
  // INSERT commits, so every 'running' row seen here either has a live lock or never will.
  Transaction tx(db);
  const auto stale = running_runs(db, false);
  // Leave an event saying when and why, at the run's last stored tick, so the history is clear.
  Statement ev = db.prepare(
      "INSERT INTO sensor_events (run_id, tick, kind, detail) "
      "SELECT r.id, coalesce((SELECT max(tick) FROM sensor_samples s WHERE s.run_id = r.id), 0), "
      "'aborted', 'run left running by a process that ended without finishing (pid ' || "
      "coalesce(r.recorder_pid, '?') || ' on ' || coalesce(r.recorder_host, '?') || ', last commit ' || "
      "coalesce(r.last_commit_at, 'none') || '); marked aborted at ' || ? "
      "FROM sensor_runs r WHERE r.id = ?");
  Statement st = db.prepare("UPDATE sensor_runs SET status = 'aborted' WHERE id = ? AND status = 'running'");
  const std::string now = utc_now_iso8601();
  int n = 0;
  for (const std::int64_t id : stale) {
    ev.bind(1, now).bind(2, id);
    ev.run();
    st.bind(1, id);
    st.run();
    n += db.changes();
  }
  tx.commit();
  return n;
}

}  // namespace rigtwin::db
