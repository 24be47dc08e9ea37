// Toolpath CSV harness: parse_toolpath_csv (what read_toolpath_csv, the executor's reader, does with a
// file's text). A refusal must be an IoError naming the source. Accepted rows must be numbered 0, 1,
// 2, ... in order and hold finite numbers.
#include <string>

#include "fuzz/fuzz_check.hpp"
#include "toothprep/planning/toolpath_io.hpp"

namespace toothprep_fuzz {
namespace {
constexpr std::string_view kCsv = "toolpath_csv";
}  // namespace

int toolpath_csv(const std::uint8_t* data, std::size_t size) {
  std::vector<toothprep::ToolpathCsvRow> rows;
  if (!accepted<toothprep::IoError>(kCsv, "toolpath CSV 'fuzz.csv' line ",
                                    [&] { rows = toothprep::parse_toolpath_csv(as_text(data, size), "fuzz.csv"); }))
    return 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    if (r.index != i) violated(kCsv, "row " + std::to_string(i) + " has index " + std::to_string(r.index));
    if (!r.p_S.allFinite() || !r.axis_S.allFinite() || !r.yaw_S.allFinite() || !std::isfinite(r.feed_mm_s) ||
        !std::isfinite(r.time_s))
      violated(kCsv, "row " + std::to_string(i) + " is not finite");
  }
  return 0;
}

}  // namespace toothprep_fuzz
