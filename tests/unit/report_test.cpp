// The run report's markdown: what the stages write (headings, paragraphs, pipe tables, code)
// becomes HTML, and nothing in it can inject markup.
#include <gtest/gtest.h>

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
