// The live page's status (monitor/live_status.hpp) against signals with a known answer: the
// rolling IEEE 1057 fit (Std 1057-2017 four-parameter fit; the reference-physics.md "Sine
// fitting" section) recovers A, f and phi within its own standard uncertainty, phi referred to
// t = 0 of the run's time axis however late in the run the window lies; Gamma is Eq. 17 of the
// seed paper, A (2 pi f)^2 / g; the traces keep every peak through decimation and stay bounded;
// the buffer holds only the windows, not the run; and the page has Chart.js built in.
#include "rigtwin/monitor/live_status.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include "rigtwin/model/kinematics.hpp"
#include "rigtwin/monitor/page.hpp"

namespace rigtwin::monitor {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Wave {
  double amplitude_m, frequency_hz, phase_rad, offset_m;
};

/// `seconds` of samples at `rate_hz` from t0_s on, one column per wave, white noise of sd `noise_m`.
daq::SampleBlock make_block(const std::vector<daq::Channel>& channels, const std::vector<Wave>& waves, double t0_s,
                            double seconds, double rate_hz, double noise_m, std::uint64_t seed) {
  daq::SampleBlock b;
  b.channels = channels;
  b.tick_resolution_s = 1e-6;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_m);
  const auto n = static_cast<std::size_t>(std::llround(seconds * rate_hz));
  for (std::size_t i = 0; i < n; ++i) {
    const double t = t0_s + static_cast<double>(i) / rate_hz;
    b.ticks.push_back(std::llround(t / b.tick_resolution_s));
    for (const auto& w : waves) {
      b.values_m.push_back(w.amplitude_m * std::sin(2 * kPi * w.frequency_hz * t + w.phase_rad) + w.offset_m + noise(rng));
    }
  }
  return b;
}

const std::vector<daq::Channel> kTwo = {{model::Table::top, model::Axis::x}, {model::Table::top, model::Axis::z}};

double phase_difference(double a, double b) { return std::remainder(a - b, 2 * kPi); }

TEST(LiveStatus, RollingFitRecoversAmplitudeFrequencyAndPhaseWithinItsUncertainty) {
  // Late in a long run (t = 500 s): the phase is still referred to t = 0 of the run's clock.
  const std::vector<Wave> waves = {{0.5e-3, 30.0, 0.7, 0.1e-3}, {0.2e-3, 29.5, -2.0, 0.0}};
  for (const double t0 : {0.0, 500.0}) {
    LiveStatus s;
    s.start_run(7, kTwo, 1e-6);
    s.add_samples(make_block(kTwo, waves, t0, 3.0, 2000.0, 5e-6, 11));
    const nlohmann::json j = s.compute();
    ASSERT_EQ(j["channels"].size(), 2U);
    EXPECT_EQ(j["run_id"], 7);
    for (std::size_t c = 0; c < 2; ++c) {
      const auto& ch = j["channels"][c];
      ASSERT_TRUE(ch["ok"].get<bool>()) << ch.dump();
      EXPECT_EQ(ch["name"], kTwo[c].name());
      const double u_a = ch["amplitude_u_mm"], u_f = ch["frequency_u_hz"], u_p = ch["phase_u_rad"];
      EXPECT_GT(u_a, 0.0);
      EXPECT_GT(u_f, 0.0);
      // 4 sigma: a genuine estimator error fails, a seed's bad luck (p ~ 6e-5) does not.
      EXPECT_NEAR(ch["amplitude_mm"].get<double>(), waves[c].amplitude_m * 1e3, 4 * u_a) << "t0 " << t0;
      EXPECT_NEAR(ch["frequency_hz"].get<double>(), waves[c].frequency_hz, 4 * u_f) << "t0 " << t0;
      EXPECT_LT(std::abs(phase_difference(ch["phase_rad"], waves[c].phase_rad)), 4 * u_p + 1e-9) << "t0 " << t0;
      // The window is the last fit_window_s = 2 s at 2 kHz: 4 000 samples, not the 6 000 sent.
      EXPECT_NEAR(ch["samples"].get<double>(), 4000.0, 2.0);
      // Eq. 17 with the fitted A and f.
      const double gamma = model::vibration_intensity(ch["amplitude_mm"].get<double>() * 1e-3, ch["frequency_hz"]);
      EXPECT_NEAR(ch["gamma"].get<double>(), gamma, 1e-4 * gamma);
      const double g_true = waves[c].amplitude_m * std::pow(2 * kPi * waves[c].frequency_hz, 2) / 9.80665;
      EXPECT_NEAR(ch["gamma"].get<double>(), g_true, 4 * ch["gamma_u"].get<double>());
    }
  }
}

TEST(LiveStatus, TracesKeepEveryPeakAndStayBounded) {
  LiveStatusOptions o;
  o.trace_window_s = 1.0;
  o.trace_buckets = 100;
  LiveStatus s(o);
  s.start_run(1, kTwo, 1e-6);
  // 30 Hz at 20 kHz: 20 000 samples in the trace window, drawn as at most 200 points.
  const daq::SampleBlock b = make_block(kTwo, {{1e-3, 30.0, 0.3, 0.0}, {0.5e-3, 31.0, 1.0, 0.0}}, 0.0, 2.0, 20000.0, 0.0, 1);
  s.add_samples(b);
  const nlohmann::json j = s.compute();
  const auto& tr = j["trace"]["channels"][0];
  const auto t = tr["t_rel_s"].get<std::vector<double>>();
  const auto y = tr["y_mm"].get<std::vector<double>>();
  ASSERT_EQ(t.size(), y.size());
  EXPECT_LE(t.size(), 200U);
  EXPECT_GE(t.size(), 150U);
  EXPECT_TRUE(std::is_sorted(t.begin(), t.end()));
  EXPECT_GE(t.front(), -1.0 - 1e-9);
  EXPECT_LE(t.back(), 1e-9);
  // The raw extremes of the window survive (min/max per bucket, not every k-th sample).
  double raw_max = -1, raw_min = 1;
  for (std::size_t i = 0; i < b.rows(); ++i) {
    if (b.time_s(i) < b.time_s(b.rows() - 1) - 1.0) continue;
    raw_max = std::max(raw_max, b.value_m(i, 0) * 1e3);
    raw_min = std::min(raw_min, b.value_m(i, 0) * 1e3);
  }
  EXPECT_NEAR(*std::max_element(y.begin(), y.end()), raw_max, 1e-5);
  EXPECT_NEAR(*std::min_element(y.begin(), y.end()), raw_min, 1e-5);
}

TEST(LiveStatus, HoldsOnlyTheWindowsNotTheRun) {
  LiveStatus s;  // fit 2 s, trace 1 s: keeps 2.5 s
  s.start_run(1, kTwo, 1e-6);
  for (int k = 0; k < 60; ++k) s.add_samples(make_block(kTwo, {{1e-3, 30, 0, 0}, {1e-3, 30, 0, 0}}, k, 1.0, 1000.0, 1e-6, 3));
  const nlohmann::json j = s.compute();
  EXPECT_NEAR(j["channels"][0]["samples"].get<double>(), 2000.0, 2.0);
  EXPECT_NEAR(j["stream_time_s"].get<double>(), 59.999, 1e-6);
  EXPECT_GT(j["latest_sample_received_unix_ms"].get<std::int64_t>(), 0);
}

TEST(LiveStatus, SaysWhyAChannelHasNoFit) {
  LiveStatus s;
  EXPECT_EQ(s.compute()["channels"].size(), 0U);  // no run yet: no channels, still valid JSON
  s.start_run(3, kTwo, 1e-6);
  s.add_samples(make_block(kTwo, {{1e-3, 30, 0, 0}, {1e-3, 30, 0, 0}}, 0.0, 0.005, 1000.0, 0, 1));  // 5 samples
  nlohmann::json j = s.compute();
  EXPECT_FALSE(j["channels"][0]["ok"].get<bool>());
  EXPECT_EQ(j["channels"][0]["note"], "waiting for samples");
  // A flat channel (a sensor that reads a constant) and a dead one (all NaN): a note, no crash.
  daq::SampleBlock b = make_block(kTwo, {{0, 30, 0, 1e-3}, {1e-3, 30, 0, 0}}, 1.0, 2.0, 1000.0, 0, 1);
  for (std::size_t r = 0; r < b.rows(); ++r) b.values_m[r * 2 + 1] = std::nan("");
  s.add_samples(b);
  j = s.compute();
  EXPECT_EQ(j["channels"][1]["note"], "waiting for samples");
  EXPECT_FALSE(j["channels"][1]["ok"].get<bool>());
  const auto& flat = j["channels"][0];
  EXPECT_TRUE(!flat["ok"].get<bool>() || flat["amplitude_mm"].get<double>() < 1e-6) << flat.dump();
}

TEST(LiveStatus, FitsOutOfOrderTicksInTimeOrder) {
  daq::SampleBlock b = make_block(kTwo, {{1e-3, 25, 0.5, 0}, {1e-3, 25, 0.5, 0}}, 0.0, 2.0, 1000.0, 1e-6, 5);
  // Swap neighbouring rows throughout, as a source with a jittery clock would deliver them.
  for (std::size_t r = 0; r + 1 < b.rows(); r += 7) {
    std::swap(b.ticks[r], b.ticks[r + 1]);
    std::swap(b.values_m[2 * r], b.values_m[2 * r + 2]);
    std::swap(b.values_m[2 * r + 1], b.values_m[2 * r + 3]);
  }
  LiveStatus s;
  s.start_run(1, kTwo, 1e-6);
  s.add_samples(b);
  const auto ch = s.compute()["channels"][0];
  ASSERT_TRUE(ch["ok"].get<bool>()) << ch.dump();
  EXPECT_NEAR(ch["frequency_hz"].get<double>(), 25.0, 4 * ch["frequency_u_hz"].get<double>());
}

TEST(LiveStatus, HealthAndTwinAppearAsSetAndTheJsonIsCachedForItsRefresh) {
  LiveStatusOptions o;
  o.refresh = std::chrono::hours(1);
  LiveStatus s(o);
  RecorderHealth h;
  h.state = "recording";
  h.samples_stored = 1234;
  h.quarantined = 2;
  h.gaps = 1;
  s.set_health(h);
  s.set_twin({{"available", false}, {"note", "no calibration"}});
  const std::string first = s.json();
  const nlohmann::json j = nlohmann::json::parse(first);
  EXPECT_EQ(j["state"], "recording");
  EXPECT_EQ(j["samples_stored"], 1234);
  EXPECT_EQ(j["quarantined"], 2);
  EXPECT_EQ(j["gaps"], 1);
  EXPECT_EQ(j["twin"]["note"], "no calibration");
  h.samples_stored = 99999;
  s.set_health(h);
  EXPECT_EQ(s.json(), first);  // within the refresh: the same text, no second computation
  LiveStatusOptions fresh;
  fresh.refresh = std::chrono::milliseconds(0);
  LiveStatus t(fresh);
  t.set_health(h);
  EXPECT_EQ(nlohmann::json::parse(t.json())["samples_stored"], 99999);
  h.samples_stored = 5;
  t.set_health(h);
  EXPECT_EQ(nlohmann::json::parse(t.json())["samples_stored"], 5);
}

TEST(LiveStatus, RefusesEmptyWindows) {
  LiveStatusOptions o;
  o.fit_window_s = 0;
  EXPECT_THROW(LiveStatus{o}, std::exception);
  o.fit_window_s = 2;
  o.trace_buckets = 0;
  EXPECT_THROW(LiveStatus{o}, std::exception);
}

// The recorder's thread appends while the server's thread (and a second reader, as five browsers
// would) computes the status: no data race (this suite runs under TSan, scripts/run-sanitizers.sh),
// and the readers see the rows as they grow.
TEST(LiveStatus, AWriterAndTwoReadersAtOnce) {
  LiveStatusOptions o;
  o.refresh = std::chrono::milliseconds(0);
  LiveStatus s(o);
  s.start_run(1, kTwo, 1e-6);
  std::atomic<bool> done{false};
  std::atomic<int> reads{0};
  auto reader = [&] {
    double last_t = -1;
    while (!done.load()) {
      const nlohmann::json j = nlohmann::json::parse(s.json());
      const double t = j["stream_time_s"];
      EXPECT_GE(t, last_t);  // the newest sample's time never goes back
      last_t = t;
      ++reads;
    }
  };
  std::thread r1(reader), r2(reader);
  // The writer waits for the readers now and then, so the three really interleave.
  const auto readers_advance = [&] {
    const int seen = reads.load();
    while (reads.load() <= seen) std::this_thread::yield();
  };
  readers_advance();
  for (int k = 0; k < 200; ++k) {
    s.add_samples(make_block(kTwo, {{1e-3, 30, 0, 0}, {1e-3, 30, 0, 0}}, 0.01 * k, 0.01, 2000.0, 1e-6, 7));
    RecorderHealth h;
    h.samples_read = static_cast<std::uint64_t>(20 * (k + 1));
    s.set_health(h);
    if (k % 20 == 19) readers_advance();
  }
  done.store(true);
  r1.join();
  r2.join();
  EXPECT_GT(reads.load(), 10);
  const nlohmann::json j = s.compute();
  EXPECT_EQ(j["samples_read"], 4000);
  EXPECT_NEAR(j["stream_time_s"].get<double>(), 1.9995, 1e-6);
}

TEST(MonitorPage, HasChartJsBuiltInAndNeedsNoNetwork) {
  const std::string page = page_html();
  EXPECT_NE(page.find("Chart.js v3.9.1"), std::string::npos);  // Debian's libjs-chart.js, inlined
  EXPECT_EQ(page.find("/*RIGTWIN_CHART_JS*/"), std::string::npos);
  EXPECT_EQ(page.find("src=\"http"), std::string::npos);
  EXPECT_EQ(page.find("href=\"http"), std::string::npos);
  EXPECT_NE(page.find("new EventSource(\"/api/events\""), std::string::npos);
  EXPECT_EQ(chart_js_source().find("</script"), std::string::npos);
  EXPECT_GT(page.size(), chart_js_source().size());
}

TEST(LiveStatus, AnAccelerometerReadsAsTheDisplacementAndTheAirAsItsMeanWithoutATrace) {
  // Issue 18's kinds: top.z's accelerometer (a = -A w^2 sin) beside the displacement sensor, and
  // the table's temperature and humidity, which are not fitted and not drawn.
  const double A = 0.3e-3, f = 24.0, w = 2 * kPi * f;
  const std::vector<daq::Channel> ch = {{model::Table::top, model::Axis::z},
                                        {model::Table::top, model::Axis::z, daq::Quantity::acceleration},
                                        {model::Table::top, model::Axis::x, daq::Quantity::temperature},
                                        {model::Table::top, model::Axis::x, daq::Quantity::humidity}};
  const std::vector<Wave> waves = {{A, f, 0.4, 0.0}, {A * w * w, f, 0.4 + kPi, 0.02}, {0.0, 0.0, 0.0, 21.5}, {0.0, 0.0, 0.0, 0.47}};
  LiveStatus s;
  s.start_run(3, ch, 1e-6);
  s.add_samples(make_block(ch, waves, 0.0, 2.5, 2000.0, 2e-6, 5));
  const nlohmann::json j = s.compute();
  ASSERT_EQ(j["channels"].size(), 4U);
  const auto& d = j["channels"][0];
  const auto& a = j["channels"][1];
  ASSERT_TRUE(d["ok"].get<bool>() && a["ok"].get<bool>()) << a.dump();
  EXPECT_EQ(a["quantity"], "acceleration");
  EXPECT_NEAR(a["amplitude_mm"].get<double>(), A * 1e3, 4 * a["amplitude_u_mm"].get<double>() + 1e-9);
  EXPECT_NEAR(a["amplitude_mm"].get<double>(), d["amplitude_mm"].get<double>(), 1e-3 * A * 1e3);
  EXPECT_LT(std::abs(phase_difference(a["phase_rad"], d["phase_rad"])), 1e-3);
  EXPECT_NEAR(a["acceleration_amplitude_m_s2"].get<double>(), A * w * w, 1e-3 * A * w * w);
  EXPECT_FALSE(j["channels"][2]["ok"].get<bool>());
  EXPECT_NEAR(j["channels"][2]["mean_c"].get<double>(), 21.5, 1e-3);
  EXPECT_NEAR(j["channels"][3]["mean_percent"].get<double>(), 47.0, 1e-3);
  EXPECT_NE(j["channels"][3]["note"].get<std::string>().find("humidity 47.00 % RH"), std::string::npos);
  // Only the displacement channel is drawn (the page's charts are displacement in mm).
  ASSERT_EQ(j["trace"]["channels"].size(), 1U);
}

}  // namespace
}  // namespace rigtwin::monitor
