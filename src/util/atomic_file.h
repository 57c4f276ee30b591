// Writing files so that nothing half-written is ever visible under the final
// name: write to "<path>.tmp.<pid>", fsync, then rename over the target.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace geodesc {

class AtomicFile {
 public:
  // Opens a temporary file beside `path`; throws Error if it cannot.
  explicit AtomicFile(const std::string& path);
  // Removes the temporary file unless Commit() succeeded.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  void Write(const void* data, size_t bytes);
  // Flushes, fsyncs and renames onto the final path; throws Error on failure
  // (for example a full disk), leaving the final path untouched.
  void Commit();

  const std::string& temp_path() const { return temp_path_; }

 private:
  std::string path_;
  std::string temp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

// Convenience wrappers over AtomicFile.
void WriteFileAtomic(const std::string& path, const std::string& contents);
void WriteFileAtomic(const std::string& path, const void* data, size_t bytes);

// Renames `from` onto `to` after fsyncing `from` (for files written by other
// libraries, e.g. cv::imwrite to a temporary name).
void CommitTempFile(const std::string& from, const std::string& to);

// A temporary path beside `path` that keeps its extension (so that encoders
// which look at the extension, e.g. cv::imwrite, still work).
std::string TempPathFor(const std::string& path);

// Reads a whole file; throws Error naming the file if it cannot.
std::vector<uint8_t> ReadFileBytes(const std::string& path);
std::string ReadFileText(const std::string& path);

}  // namespace geodesc
