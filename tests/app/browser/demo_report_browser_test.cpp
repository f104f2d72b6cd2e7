// The real report of `rigtwin demo` rendered in headless Chromium (Debian package `chromium`):
// the demo runs once into a temporary folder (about 1-3 minutes: small twins), then
//  - the page has no external references and every plot (<svg>) holds at least one data series
//    with marks, and the figures the demo must produce are there (density vs frequency and vs
//    Gamma, traces, PSD);
//  - running the demo again adds nothing to the database;
//  - the screenshot is far from blank (a blank 1200x2400 page is ~13 kB as PNG, the demo page
//    several hundred kB; the bar is 60 kB, as in report_test.cpp).
// CTest labels: browser, long (not in the default suite: it needs chromium and minutes).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "run_cli.hpp"

namespace rigtwin::test {
namespace {

namespace fs = std::filesystem;

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

std::int64_t rows(const fs::path& db) {
  const auto r = run_cli({"export", "table", "simulations", "--db", db.string()});
  return static_cast<std::int64_t>(std::count(r.out.begin(), r.out.end(), '\n'));
}

TEST(DemoReportBrowser, DemoReportRendersWithDataInEveryPlot) {
  TempDir dir;
  const fs::path demo = dir.path / "demo";
  const auto first = run_cli({"demo", "--dir", demo.string(), "--examples", std::string(RIGTWIN_SOURCE_DIR) + "/examples"});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const fs::path html = demo / "report.html";
  ASSERT_TRUE(fs::exists(html)) << first.out;
  EXPECT_NE(first.out.find(html.string()), std::string::npos) << first.out;  // says where it went
  std::stringstream ss;
  ss << std::ifstream(html).rdbuf();
  const std::string page = ss.str();
  std::string low = page;
  std::transform(low.begin(), low.end(), low.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* bad : {"http:", "https:", "src=", "<link", "<script", "url(", "@import", "<img", "<iframe"})
    EXPECT_EQ(low.find(bad), std::string::npos) << bad;
  // Every <svg> holds at least one series group with marks.
  std::size_t plots = 0;
  for (std::size_t p = page.find("<svg"); p != std::string::npos; p = page.find("<svg", p + 1)) {
    const std::string svg = page.substr(p, page.find("</svg>", p) - p);
    ++plots;
    const std::size_t g = svg.find("<g class=\"series\"");
    ASSERT_NE(g, std::string::npos) << "plot " << plots << " has no data series";
    const std::string marks = svg.substr(g);
    EXPECT_TRUE(marks.find("<circle") != std::string::npos || marks.find("<path") != std::string::npos)
        << "plot " << plots << " has no marks";
  }
  EXPECT_GE(plots, 5u);  // density-frequency, density-Gamma, >= 2 traces, PSD
  EXPECT_EQ(count(page, "Not available"), 0u) << "a section of the demo report is empty";

  const std::int64_t before = rows(demo / "rigtwin-demo.db");
  const auto second = run_cli({"demo", "--dir", demo.string(), "--examples", std::string(RIGTWIN_SOURCE_DIR) + "/examples"});
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(rows(demo / "rigtwin-demo.db"), before);

  if (!fs::exists("/usr/bin/chromium")) GTEST_SKIP() << "no /usr/bin/chromium; the HTML checks passed";
  const fs::path png = dir.path / "demo-report.png";
  const std::string cmd = "timeout 120 /usr/bin/chromium --headless --no-sandbox --disable-gpu "
                          "--disable-background-networking --disable-component-update --disable-sync --no-first-run "
                          "--hide-scrollbars --user-data-dir=" +
                          (dir.path / "profile").string() + " --screenshot=" + png.string() +
                          " --window-size=1200,2400 file://" + html.string() + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  ASSERT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 60000u);
}

}  // namespace
}  // namespace rigtwin::test
