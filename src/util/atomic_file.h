// Writing files so that nothing half-written is ever visible under the final
// name: write to "<path>.tmp.<pid>", fsync, then rename over the target. And
// nothing left behind by a failed run: output paths checked before the work,
// output directories it made removed again while empty.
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

// Throws Error naming `path` unless a file can be written there the way
// AtomicFile writes it: `path` is no directory, and its directory exists and
// is writable. Commands that write at the end of a long run check first.
void CheckCanWrite(const std::string& path);

// An output directory, created with its missing parents by the constructor
// (throws Error naming `path` if it cannot). Unless Keep() is called, the
// destructor removes the directories it created that are still empty: a run
// that fails leaves no empty directory behind (files it finished stay).
class OutputDirectory {
 public:
  explicit OutputDirectory(const std::string& path);
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;
  void Keep() { keep_ = true; }

 private:
  void RemoveCreated();

  std::vector<std::string> created_;  // deepest first
  bool keep_ = false;
};

// Reads a whole file; throws Error naming the file if it cannot.
std::vector<uint8_t> ReadFileBytes(const std::string& path);
std::string ReadFileText(const std::string& path);

}  // namespace geodesc
