#include "evaluation/markdown_table.h"

#include <cmath>
#include <sstream>

namespace geodesc::markdown {

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

std::string Thousands(double v) {
  std::string s = std::to_string(std::llround(v));
  const int first = s[0] == '-' ? 1 : 0;
  for (int i = static_cast<int>(s.size()) - 3; i > first; i -= 3) s.insert(static_cast<size_t>(i), ",");
  return s;
}

std::string Row(const std::vector<std::string>& cells) {
  std::string s = "|";
  for (const std::string& c : cells) s += " " + c + " |";
  return s + "\n";
}

std::string Rule(size_t n) {
  std::string s = "|";
  for (size_t i = 0; i < n; ++i) s += " --- |";
  return s + "\n";
}

std::string DescriptorLabel(const std::string& kind) {
  if (kind == "sift") return "SIFT";
  if (kind == "rootsift") return "RootSIFT";
  if (kind == "dspsift") return "DSP-SIFT";
  if (kind == "geodesc") return "GeoDesc";
  if (kind == "tfeat") return "TFeat";
  if (kind == "colmap" || kind == "colmap-sift") return "COLMAP SIFT";
  return kind;
}

std::string DemoteHeadings(const std::string& markdown) {
  std::istringstream in(markdown);
  std::string out, line;
  bool code = false;
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0) code = !code;
    out += (!code && line.rfind("#", 0) == 0 ? "#" : "") + line + "\n";
  }
  return out;
}

}  // namespace geodesc::markdown
