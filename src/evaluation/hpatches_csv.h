// The descriptor files of the official HPatches benchmark, so that results can
// be cross-checked with its Python code: <descr_dir>/<name>/<seq>/<type>.csv,
// one row per patch (in patch order), values separated by commas, no header.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace geodesc {

// Writes one matrix (CV_32F: "%.7g", CV_8U: integers) atomically.
void WriteDescriptorCsv(const std::string& path, const cv::Mat& descriptors);

// Reads one file as CV_32F; throws Error naming the file (and line) for a
// missing or empty file, a value that is not a number, or rows of unequal length.
cv::Mat ReadDescriptorCsv(const std::string& path);

// The 16 descriptor matrices of one sequence (HPatchesImageTypes() order).
void WriteSequenceDescriptors(const std::string& seq_dir, const std::vector<cv::Mat>& by_type);
// Reads them back, checking 16 files with `patches` rows (0: any, but equal) each.
std::vector<cv::Mat> ReadSequenceDescriptors(const std::string& seq_dir, size_t patches = 0);

}  // namespace geodesc
