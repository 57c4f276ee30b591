#include "util/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "util/error.h"

namespace geodesc {
namespace fs = std::filesystem;

namespace {

void FsyncPath(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

std::string TempPathFor(const std::string& path) {
  fs::path p(path);
  std::string stem = p.stem().string();
  std::string name = "." + stem + ".tmp" + std::to_string(::getpid()) + p.extension().string();
  return (p.parent_path() / name).string();
}

AtomicFile::AtomicFile(const std::string& path) : path_(path), temp_path_(TempPathFor(path)) {
  out_.open(temp_path_, std::ios::binary | std::ios::trunc);
  Check(out_.is_open(), path + ": cannot create file (" + std::strerror(errno) + ")");
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(temp_path_.c_str());
  }
}

void AtomicFile::Write(const void* data, size_t bytes) {
  out_.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
}

void AtomicFile::Commit() {
  out_.flush();
  bool ok = out_.good();
  out_.close();
  Check(ok && !out_.fail(), path_ + ": write failed (disk full?)");
  CommitTempFile(temp_path_, path_);
  committed_ = true;
}

void CommitTempFile(const std::string& from, const std::string& to) {
  int fd = ::open(from.c_str(), O_RDONLY);
  Check(fd >= 0, to + ": temporary file vanished before commit");
  int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) {
    std::remove(from.c_str());
    throw Error(to + ": fsync failed (" + std::strerror(errno) + ")");
  }
  if (std::rename(from.c_str(), to.c_str()) != 0) {
    std::string why = std::strerror(errno);
    std::remove(from.c_str());
    throw Error(to + ": cannot rename temporary file (" + why + ")");
  }
  std::string dir = fs::path(to).parent_path().string();
  FsyncPath(dir.empty() ? "." : dir);
}

void WriteFileAtomic(const std::string& path, const void* data, size_t bytes) {
  AtomicFile file(path);
  file.Write(data, bytes);
  file.Commit();
}

void WriteFileAtomic(const std::string& path, const std::string& contents) {
  WriteFileAtomic(path, contents.data(), contents.size());
}

void CheckCanWrite(const std::string& path) {
  std::error_code ec;
  Check(!path.empty(), "empty output path");
  Check(!fs::is_directory(path, ec), path + ": is a directory, expected a file");
  const fs::path parent = fs::path(path).parent_path();
  const std::string dir = parent.empty() ? "." : parent.string();
  Check(fs::exists(dir, ec), path + ": directory " + dir + " does not exist");
  Check(fs::is_directory(dir, ec), path + ": " + dir + " is not a directory");
  Check(::access(dir.c_str(), W_OK | X_OK) == 0,
        path + ": cannot write in " + dir + " (" + std::strerror(errno) + ")");
}

OutputDirectory::OutputDirectory(const std::string& path) {
  std::error_code ec;
  fs::path p(path);
  if (!p.has_filename()) p = p.parent_path();  // "out/"
  for (fs::path q = p; !q.empty() && !fs::exists(q, ec); q = q.parent_path()) {
    created_.push_back(q.string());
    if (q == q.parent_path()) break;
  }
  Check(!fs::exists(p, ec) || fs::is_directory(p, ec), path + ": exists and is not a directory");
  fs::create_directories(p, ec);
  if (!fs::is_directory(p)) {
    const std::string why = ec ? ec.message() : "a parent is not a directory";
    RemoveCreated();  // whatever part of the path it did make
    throw Error(path + ": cannot create output directory (" + why + ")");
  }
}

OutputDirectory::~OutputDirectory() {
  if (!keep_) RemoveCreated();
}

void OutputDirectory::RemoveCreated() {
  std::error_code ec;
  for (const std::string& dir : created_) fs::remove(dir, ec);  // fails, as wanted, once not empty
  created_.clear();
}

std::vector<uint8_t> ReadFileBytes(const std::string& path) {
  std::error_code ec;
  Check(fs::exists(path, ec), path + ": no such file");
  Check(!fs::is_directory(path, ec), path + ": is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  Check(in.is_open(), path + ": cannot open (" + std::strerror(errno) + ")");
  in.seekg(0, std::ios::end);
  std::streamoff size = in.tellg();
  Check(size >= 0, path + ": cannot determine size");
  in.seekg(0);
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  if (size > 0) in.read(reinterpret_cast<char*>(bytes.data()), size);
  Check(in.good() || in.eof(), path + ": read error");
  return bytes;
}

std::string ReadFileText(const std::string& path) {
  std::vector<uint8_t> bytes = ReadFileBytes(path);
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace geodesc
