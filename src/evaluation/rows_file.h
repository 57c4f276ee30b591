// The rows files of the studies (configs/study/rows.txt,
// configs/reconstruction/rows.txt): one row per line as whitespace-separated
// words, the row's name first; blank lines and lines starting with '#' are
// not rows.
#pragma once

#include <string>
#include <vector>

namespace geodesc {

// The words of each row of the rows file text `text`, in file order.
std::vector<std::vector<std::string>> RowsFileWords(const std::string& text);

}  // namespace geodesc
