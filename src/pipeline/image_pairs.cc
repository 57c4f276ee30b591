#include "pipeline/image_pairs.h"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc {

std::vector<std::pair<int, int>> SelectImagePairs(const std::vector<std::string>& names, const std::string& scheme) {
  const int n = static_cast<int>(names.size());
  std::vector<std::pair<int, int>> pairs;
  std::string s = scheme;
  if (s == "auto") s = n <= 40 ? "exhaustive" : "sequential:12";
  if (s == "exhaustive") {
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) pairs.emplace_back(i, j);
    return pairs;
  }
  if (s.rfind("sequential:", 0) == 0) {
    int window = std::atoi(s.c_str() + 11);
    Check(window >= 1, "pairs: sequential window must be >= 1 (e.g. sequential:10)");
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j <= std::min(n - 1, i + window); ++j) pairs.emplace_back(i, j);
    return pairs;
  }
  // A list of "name1 name2" lines; names are file names (no directories).
  std::map<std::string, int> index;
  for (int i = 0; i < n; ++i) {
    std::string base = names[i].substr(names[i].find_last_of('/') + 1);
    index[base] = i;
  }
  std::istringstream in(ReadFileText(scheme));
  std::string line;
  std::set<std::pair<int, int>> seen;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream fields(line);
    std::string a, b;
    if (!(fields >> a)) continue;
    Check(static_cast<bool>(fields >> b), scheme + ":" + std::to_string(line_no) + ": expected two image names");
    Check(index.count(a) && index.count(b), scheme + ":" + std::to_string(line_no) + ": unknown image " +
                                                (index.count(a) ? b : a));
    int i = index[a], j = index[b];
    if (i == j) continue;
    auto p = std::minmax(i, j);
    if (seen.insert(p).second) pairs.emplace_back(p.first, p.second);
  }
  Check(!pairs.empty(), scheme + ": no image pairs listed");
  return pairs;
}

}  // namespace geodesc
