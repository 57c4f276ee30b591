// Little-endian binary helpers: a growing byte buffer to write into, and a
// bounds-checked reader that throws Error instead of reading past the end.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "util/error.h"

namespace geodesc {

class ByteWriter {
 public:
  template <typename T>
  void Put(const T& value) { Append(&value, sizeof(T)); }
  void Append(const void* data, size_t size) {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
  }
  void PadTo(size_t size) { if (bytes_.size() < size) bytes_.resize(size, 0); }
  std::vector<uint8_t>& bytes() { return bytes_; }
  size_t size() const { return bytes_.size(); }

 private:
  std::vector<uint8_t> bytes_;
};

class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size, std::string name)
      : data_(data), size_(size), name_(std::move(name)) {}
  template <typename T>
  T Get() {
    T value;
    Read(&value, sizeof(T));
    return value;
  }
  void Read(void* out, size_t bytes) {
    Require(bytes);
    // memcpy from/to nullptr is undefined even for 0 bytes (an empty
    // vector's data(); found by fuzzing the scene index).
    if (bytes) std::memcpy(out, data_ + pos_, bytes);
    pos_ += bytes;
  }
  const uint8_t* Skip(size_t bytes) {
    Require(bytes);
    const uint8_t* p = data_ + pos_;
    pos_ += bytes;
    return p;
  }
  void Seek(size_t pos) {
    Check(pos <= size_, name_ + ": truncated file (offset " + std::to_string(pos) + " beyond end)");
    pos_ = pos;
  }
  void Require(size_t bytes) const {
    Check(bytes <= size_ - pos_, name_ + ": truncated file (needs " + std::to_string(bytes) +
                                     " more bytes at offset " + std::to_string(pos_) + ")");
  }
  size_t pos() const { return pos_; }
  size_t remaining() const { return size_ - pos_; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  std::string name_;
};

}  // namespace geodesc
