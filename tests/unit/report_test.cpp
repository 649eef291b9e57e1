// The run report's markdown: what the stages write (headings, paragraphs, pipe tables, code)
// becomes HTML, and nothing in it can inject markup.
#include <gtest/gtest.h>

#include "interpretation_metrics.hpp"
#include "run_report.hpp"

namespace semap::evaluate {
namespace {

TEST(RunReport, MarkdownTablesHeadingsAndCodeBecomeHtmlAndTextIsEscaped) {
  const std::string md =
      "# Registration <b>\n\nErrors of `map_from_scan` relative to the first scan\nand more.\n\n| run | error cm |\n|---|---|\n| a & b | 0.09 |\n";
  const std::string html = markdown_to_html(md, 2);
  EXPECT_EQ(html,
            "<h3>Registration &lt;b&gt;</h3>\n<p>Errors of <code>map_from_scan</code> relative to the first scan and more.</p>\n"
            "<table>\n<tr><th>run</th><th>error cm</th></tr>\n<tr><td>a &amp; b</td><td>0.09</td></tr>\n</table>\n");
}

}  // namespace
}  // namespace semap::evaluate

namespace semap::evaluate {
namespace {

// With no knob in the truth and six found, recall is undefined: "recall 1.00" said the opposite
// of what happened (issue 31).
TEST(InterpretationReport, PrecisionAndRecallArePrintedOnlyWhereTheyAreDefined) {
  const nlohmann::json error = {{"median", 0.0}, {"worst", 0.0}};
  auto fixtures = [&](int truth, int found, const nlohmann::json& precision, const nlohmann::json& recall) {
    return nlohmann::json{{"truth", truth}, {"found", found}, {"matched", 0}, {"precision", precision}, {"recall", recall},
                          {"centre_error_cm", error}, {"centre_error_3d_cm", error}, {"missed", nlohmann::json::array()}};
  };
  const nlohmann::json metrics = {{"planes", {{"summary", nlohmann::json::object()}}},
                                  {"knobs", fixtures(0, 6, 0.0, nullptr)}, {"handles", fixtures(3, 0, nullptr, 0.0)}};
  const std::string report = interpretation_report(metrics);
  EXPECT_NE(report.find("recall undefined (none in the truth)"), std::string::npos) << report;
  EXPECT_NE(report.find("precision undefined (none found)"), std::string::npos) << report;
  EXPECT_EQ(report.find("1.00"), std::string::npos) << report;
}

}  // namespace
}  // namespace semap::evaluate
