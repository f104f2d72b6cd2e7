// The live page, assembled once from the two embedded files (see page.hpp).
#include "rigtwin/monitor/page.hpp"

#include <stdexcept>

namespace rigtwin::monitor {
namespace embedded {
std::string_view monitor_html();  // generated from monitor/page/monitor.html
std::string_view chart_js();      // generated from Debian's chart.min.js
}  // namespace embedded

std::string_view chart_js_source() { return embedded::chart_js(); }

std::string page_html() {
  static const std::string page = [] {
    constexpr std::string_view kSlot = "/*RIGTWIN_CHART_JS*/";
    const std::string_view html = embedded::monitor_html();
    const std::string_view js = embedded::chart_js();
    const std::size_t at = html.find(kSlot);
    // Both are checked by the build's tests; a page without its slot, or a library that could
    // close the <script> element early, is a build defect, not a run-time condition.
    if (at == std::string_view::npos || js.find("</script") != std::string_view::npos) {
      throw std::logic_error("monitor page: the embedded page has no Chart.js slot or Chart.js contains </script");
    }
    std::string out;
    out.reserve(html.size() + js.size());
    out.append(html.substr(0, at)).append(js).append(html.substr(at + kSlot.size()));
    return out;
  }();
  return page;
}

}  // namespace rigtwin::monitor
