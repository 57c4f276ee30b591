// Integers from JSON that came from outside. nlohmann's get<int>() converts
// whatever number is there: 9e9 or 1e300 to int is undefined behaviour (found
// by fuzzing the model file), -1 to size_t wraps. JsonInteger accepts only an
// integer literal within T's range and throws Error naming `what` otherwise.
#pragma once

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>

#include "util/error.h"

namespace geodesc {

template <typename T>
T JsonInteger(const nlohmann::json& v, const std::string& what) {
  static_assert(std::is_integral_v<T>, "JsonInteger reads integers");
  Check(v.is_number_integer(), what + " must be an integer");
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    Check(u <= static_cast<uint64_t>(std::numeric_limits<T>::max()), what + " is out of range");
    return static_cast<T>(u);
  }
  const int64_t i = v.get<int64_t>();
  Check(std::is_signed_v<T> ? i >= static_cast<int64_t>(std::numeric_limits<T>::min()) : i >= 0,
        what + " is out of range");
  Check(!std::is_signed_v<T> || i <= static_cast<int64_t>(std::numeric_limits<T>::max()), what + " is out of range");
  return static_cast<T>(i);
}

}  // namespace geodesc
