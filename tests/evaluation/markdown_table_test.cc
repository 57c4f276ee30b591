// The Markdown helpers of the generated reports.
#include "evaluation/markdown_table.h"

#include <gtest/gtest.h>

namespace geodesc::markdown {
namespace {

TEST(MarkdownTable, NumbersAndRows) {
  EXPECT_EQ(Fixed(0.4126, 3), "0.413");
  EXPECT_EQ(Thousands(14795.6), "14,796");
  EXPECT_EQ(Row({"a", "b"}), "| a | b |\n");
  EXPECT_EQ(Rule(2), "| --- | --- |\n");
}

TEST(MarkdownTable, DescriptorLabels) {
  EXPECT_EQ(DescriptorLabel("dspsift"), "DSP-SIFT");
  EXPECT_EQ(DescriptorLabel("colmap"), "COLMAP SIFT");
  EXPECT_EQ(DescriptorLabel("colmap-sift"), "COLMAP SIFT");
  EXPECT_EQ(DescriptorLabel("hardnet"), "hardnet");
}

TEST(MarkdownTable, DemoteHeadingsLeavesCodeAlone) {
  EXPECT_EQ(DemoteHeadings("# Title\ntext\n## Part\n```\n# a shell comment\n```\n"),
            "## Title\ntext\n### Part\n```\n# a shell comment\n```\n");
}

}  // namespace
}  // namespace geodesc::markdown
