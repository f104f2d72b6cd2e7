#pragma once
// The live monitor's page (monitor/page/monitor.html) with Chart.js inlined: both are built into
// the binary (cmake/RigtwinEmbed.cmake), so the page needs no network and no file at run time.
#include <string>
#include <string_view>

namespace rigtwin::monitor {

/// The whole page, one self-contained HTML document (docs/monitor.md "The page").
[[nodiscard]] std::string page_html();
/// The embedded Chart.js (Debian's libjs-chart.js, MIT licence), as shipped.
[[nodiscard]] std::string_view chart_js_source();

}  // namespace rigtwin::monitor
