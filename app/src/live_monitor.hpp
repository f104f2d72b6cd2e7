#pragma once
// `--serve [ADDR:]PORT [--token [T]]` for `daq record` and `monitor` (issue 17): the flags, and
// the live monitor they start — the HTTP server (monitor/http_server.hpp) serving a LiveStatus
// (monitor/live_status.hpp), fed by the recorder as a RecordObserver or by a follower.
#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "rigtwin/monitor/http_server.hpp"
#include "rigtwin/monitor/live_status.hpp"
#include "rigtwin/record/recorder.hpp"

namespace rigtwin::app {

struct ServeFlags {
  std::string serve;         ///< [ADDR:]PORT; empty: no server
  CLI::Option* token_option = nullptr;
  std::string token;         ///< given value, or empty with --token alone (random)
  std::string fit_window_s;  ///< the rolling fit's window
};
/// Adds --serve, --token and --fit-window-s to `cmd`.
void add_serve_options(CLI::App* cmd, ServeFlags& flags);

/// The status's live twin for a recording of `experiment_id` into `db_file` (docs/monitor.md
/// "The live twin"): the prediction from the experiment's powder's active calibration at the
/// vibration now measured (twin/calibrated_surrogate.hpp), or a note saying what is missing.
void attach_live_twin(monitor::LiveStatus& status, const std::string& db_file, std::optional<std::int64_t> experiment_id);

/// The server and what it serves. Constructed before anything is recorded, so a port in use, a
/// non-loopback address without --token or a bad token fails first (InputError naming the flag).
/// `before_serving` prepares the status (the live twin) before the first request can see it.
/// Prints the page's URL (with its token) on stderr.
class LiveMonitor final : public record::RecordObserver {
 public:
  LiveMonitor(const ServeFlags& flags, const std::string& source_label,
              const std::function<void(monitor::LiveStatus&)>& before_serving = {});
  ~LiveMonitor() override;
  LiveMonitor(const LiveMonitor&) = delete;
  LiveMonitor& operator=(const LiveMonitor&) = delete;

  [[nodiscard]] monitor::LiveStatus& status() { return *mStatus; }
  [[nodiscard]] std::string url() const { return mServer->url(); }

  void on_run_started(std::int64_t run_id, const std::vector<daq::Channel>& channels, double tick_resolution_s) override;
  void on_samples(const daq::SampleBlock& block, std::size_t rows) override;
  void on_progress(const record::RecordProgress& progress) override;
  void on_finished(const std::string& status, const record::RecordProgress& progress) override;

 private:
  void set_health(const std::string& state, const record::RecordProgress& p);

  std::string mSource;
  std::unique_ptr<monitor::LiveStatus> mStatus;
  std::unique_ptr<monitor::Server> mServer;
  std::chrono::steady_clock::time_point mLastHealth{};
};

}  // namespace rigtwin::app
