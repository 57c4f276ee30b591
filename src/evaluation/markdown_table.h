// Number formatting and table rows for the generated Markdown reports
// (results_report, reconstruction_report).
#pragma once

#include <string>
#include <vector>

namespace geodesc::markdown {

std::string Fixed(double v, int digits);  // "0.413"
std::string Thousands(double v);          // "14,796" (rounded)
std::string Row(const std::vector<std::string>& cells);  // "| a | b |\n"
std::string Rule(size_t n);                               // "| --- | --- |\n"
// How tables name a descriptor kind: "dspsift" -> "DSP-SIFT"; "colmap" and
// "colmap-sift" (COLMAP's own pipeline) -> "COLMAP SIFT"; others as they are.
std::string DescriptorLabel(const std::string& kind);
// One more '#' on every heading line (outside ``` blocks): a generated document
// becomes a section of another.
std::string DemoteHeadings(const std::string& markdown);

}  // namespace geodesc::markdown
