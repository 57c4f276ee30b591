// The message of the geodesc::Error that `f` throws ("" if it throws none), so
// tests can check that an error names the file and the problem.
#pragma once

#include <string>

#include "util/error.h"

namespace geodesc::testing {

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace geodesc::testing
