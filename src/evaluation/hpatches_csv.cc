#include "evaluation/hpatches_csv.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "evaluation/hpatches_dataset.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc {
namespace fs = std::filesystem;

void WriteDescriptorCsv(const std::string& path, const cv::Mat& d) {
  Check(d.type() == CV_32F || d.type() == CV_8U, path + ": descriptors must be float32 or uint8");
  AtomicFile file(path);
  std::string line;
  char buf[32];
  for (int r = 0; r < d.rows; ++r) {
    line.clear();
    for (int c = 0; c < d.cols; ++c) {
      if (c) line += ',';
      if (d.type() == CV_8U) std::snprintf(buf, sizeof(buf), "%d", d.at<uint8_t>(r, c));
      else std::snprintf(buf, sizeof(buf), "%.7g", static_cast<double>(d.at<float>(r, c)));
      line += buf;
    }
    line += '\n';
    file.Write(line.data(), line.size());
  }
  file.Commit();
}

cv::Mat ReadDescriptorCsv(const std::string& path) {
  std::ifstream in(path);
  Check(in.good(), path + ": cannot open (expected an HPatches descriptor .csv)");
  std::vector<float> values;
  int cols = -1, rows = 0;
  std::string line;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    int n = 0;
    const char* p = line.c_str();
    while (true) {
      char* end = nullptr;
      errno = 0;
      float v = std::strtof(p, &end);
      Check(end != p && errno != ERANGE,
            path + ":" + std::to_string(rows + 1) + ": not a comma-separated row of numbers");
      values.push_back(v);
      ++n;
      p = end;
      while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
      if (*p == '\0') break;
      Check(*p == ',', path + ":" + std::to_string(rows + 1) + ": values must be separated by commas");
      ++p;
    }
    if (cols < 0) cols = n;
    Check(n == cols, path + ":" + std::to_string(rows + 1) + ": " + std::to_string(n) + " values, the first row has " +
                         std::to_string(cols));
    ++rows;
  }
  Check(rows > 0, path + ": empty descriptor file");
  return cv::Mat(rows, cols, CV_32F, values.data()).clone();
}

void WriteSequenceDescriptors(const std::string& seq_dir, const std::vector<cv::Mat>& by_type) {
  Check(by_type.size() == static_cast<size_t>(kHPatchesImageCount), seq_dir + ": needs 16 descriptor matrices");
  std::error_code ec;
  fs::create_directories(seq_dir, ec);
  Check(fs::is_directory(seq_dir), seq_dir + ": cannot create the directory");
  for (size_t i = 0; i < by_type.size(); ++i)
    WriteDescriptorCsv((fs::path(seq_dir) / (HPatchesImageTypes()[i] + ".csv")).string(), by_type[i]);
}

std::vector<cv::Mat> ReadSequenceDescriptors(const std::string& seq_dir, size_t patches) {
  std::vector<cv::Mat> out;
  for (const std::string& type : HPatchesImageTypes()) {
    std::string path = (fs::path(seq_dir) / (type + ".csv")).string();
    cv::Mat d = ReadDescriptorCsv(path);
    if (patches == 0 && !out.empty()) patches = static_cast<size_t>(out[0].rows);
    if (patches > 0)
      Check(static_cast<size_t>(d.rows) == patches,
            path + ": " + std::to_string(d.rows) + " rows, expected " + std::to_string(patches) + " (one per patch)");
    if (!out.empty())
      Check(d.cols == out[0].cols, path + ": dimension " + std::to_string(d.cols) + ", ref.csv has " +
                                       std::to_string(out[0].cols));
    out.push_back(d);
  }
  return out;
}

}  // namespace geodesc
