#include "evaluation/rows_file.h"

#include <sstream>

namespace geodesc {

std::vector<std::vector<std::string>> RowsFileWords(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string s; words >> s;) w.push_back(s);
    if (!w.empty() && w[0][0] != '#') rows.push_back(std::move(w));
  }
  return rows;
}

}  // namespace geodesc
