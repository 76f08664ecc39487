// core/text.hpp: the string helpers shared by the report and the reproduction table.
#include "core/text.hpp"

#include <gtest/gtest.h>

using namespace iterum::text;

TEST(Text, Trim) {
  EXPECT_EQ(trim("  a b  "), "a b");
  EXPECT_EQ(trim("   "), "");
  EXPECT_EQ(trim(""), "");
  EXPECT_EQ(trim("\ta "), "\ta");  // spaces only
}

TEST(Text, MarkdownCell) {
  EXPECT_EQ(md("a|b"), "a\\|b");
  EXPECT_EQ(md("one\ntwo\r\n"), "one two  ");
  EXPECT_EQ(md("plain"), "plain");
}

TEST(Text, Html) { EXPECT_EQ(html("<a href=\"x\">&</a>"), "&lt;a href=&quot;x&quot;&gt;&amp;&lt;/a&gt;"); }

TEST(Text, Split) {
  EXPECT_EQ(split("a,b,,c", ','), (std::vector<std::string>{"a", "b", "", "c"}));
  EXPECT_EQ(split("", ','), (std::vector<std::string>{""}));
  EXPECT_EQ(split("x,y\r", ','), (std::vector<std::string>{"x", "y"}));
}

TEST(Text, StartsWithFormatUnit) {
  EXPECT_TRUE(starts_with("error_um", "error_"));
  EXPECT_FALSE(starts_with("err", "error_"));
  EXPECT_EQ(format("%.4g", 0.5), "0.5");
  EXPECT_EQ(format("%+.1f %%", 12.34), "+12.3 %");
  EXPECT_EQ(pretty_unit("um"), "\xC2\xB5m");
  EXPECT_EQ(pretty_unit("1"), "");
  EXPECT_EQ(pretty_unit("mm"), "mm");
}
