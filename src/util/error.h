// Errors raised by the library. The library never exits the process and never
// prints to stdout: it throws geodesc::Error with a one-line message that names
// the file and the problem; the CLI turns it into "geodesc: <message>" + exit 1.
#pragma once

#include <stdexcept>
#include <string>

namespace geodesc {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Throws Error(message) when `condition` is false.
inline void Check(bool condition, const std::string& message) {
  if (!condition) throw Error(message);
}

}  // namespace geodesc
