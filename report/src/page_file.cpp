// See page_file.hpp.
#include "rigtwin/report/page_file.hpp"

#include <fmt/format.h>

#include <fstream>

#include "rigtwin/model/error.hpp"
#include "rigtwin/report/html.hpp"

namespace rigtwin::report {

void write_report_file(const ReportData& data, const std::filesystem::path& out) {
  const std::filesystem::path tmp = out.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) throw InputError(out.string(), "cannot write the report here");
    write_report_html(data, f);
    f.flush();
    if (!f) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw InputError(out.string(), "writing the report failed (disk full?)");
    }
  }
  std::filesystem::rename(tmp, out);
}

}  // namespace rigtwin::report
