// The studies' rows files: words per row, blank and comment lines skipped.
#include "evaluation/rows_file.h"

#include <gtest/gtest.h>

namespace geodesc {
namespace {

TEST(RowsFile, WordsOfEachRow) {
  const std::string text = "# row  data  overrides\nreference   all\n\n   \nnext\tall  a=1 b=2\n#skipped x\nlast";
  EXPECT_EQ(RowsFileWords(text), (std::vector<std::vector<std::string>>{
                                     {"reference", "all"}, {"next", "all", "a=1", "b=2"}, {"last"}}));
  EXPECT_TRUE(RowsFileWords("").empty());
}

}  // namespace
}  // namespace geodesc
