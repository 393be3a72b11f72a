// One Table, three renderings: widths and alignment in text, the Markdown rule, escaped HTML.
#include "snnpilot/common/table.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "snnpilot/common/markup.hpp"

using namespace snnpilot;

namespace {
Table sample() {
  Table t({{"name", -6}, {"value [deg]", 7, "value"}, {"note", 0, "", "a <note>"}});
  t.add_row({"PID", "2.72", "x & y"});
  t.add_row({"longer-name", "10.5", ""});
  return t;
}
}  // namespace

TEST(Table, TextPadsToTheWidthsAndLeavesOutWidthZero) {
  EXPECT_EQ(sample().text("  "),
            "  name     value\n"
            "  PID       2.72\n"
            "  longer-name    10.5\n");  // a cell wider than its column is not cut
}

TEST(Table, MarkdownHasTheHeaderTheRuleAndEveryColumn) {
  EXPECT_EQ(
      sample().markdown(),
      "| name | value [deg] | note |\n|---|---|---|\n| PID | 2.72 | x & y |\n| longer-name | 10.5 | |\n");
}

TEST(Table, MarkdownWritesAnEmptyHeaderOrCellAsOneSpace) {
  Table t({{""}, {"bytes"}});
  t.add_row({"flash", ""});
  EXPECT_EQ(t.markdown(), "| | bytes |\n|---|---|\n| flash | |\n");
}

TEST(Table, HtmlEscapesHeadersAndCells) {
  EXPECT_EQ(sample().html(),
            "<table><tr><th>name</th><th>value [deg]</th><th>a &lt;note&gt;</th></tr>\n"
            "<tr><td>PID</td><td>2.72</td><td>x &amp; y</td></tr>\n"
            "<tr><td>longer-name</td><td>10.5</td><td></td></tr>\n</table>\n");
  EXPECT_EQ(markup_escape("\"a\" <b> & c"), "&quot;a&quot; &lt;b&gt; &amp; c");
}

TEST(Table, ARowOfTheWrongWidthIsRefused) {
  Table t({{"a", 3}, {"b", 3}});
  EXPECT_THROW(t.add_row({"1"}), std::invalid_argument);
  EXPECT_THROW(t.add_row({"1", "2", "3"}), std::invalid_argument);
  EXPECT_NO_THROW(t.add_row({"1", "2"}));
}
