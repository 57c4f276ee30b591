// Skips a test whose subject is a CPU-specific path when this CPU (or
// GEODESC_CPU_DISABLE) rules it out, and says so in the test's output.
#pragma once

#include <gtest/gtest.h>

#include "util/cpu_features.h"

#define GEODESC_SKIP_WITHOUT_AVX512()                                                               \
  if (!::geodesc::HasAvx512Kernels(::geodesc::HostCpu()))                                           \
  GTEST_SKIP() << "no AVX-512F on " << ::geodesc::HostCpu().Label() << ": the AVX-512 kernel is not run here"

#define GEODESC_SKIP_WITHOUT_BF16()                                         \
  if (const std::string why = ::geodesc::Bf16Unavailable(::geodesc::HostCpu()); !why.empty()) \
  GTEST_SKIP() << why

// The opposite: a test of the fallback taken where bf16 cannot run.
#define GEODESC_SKIP_WITH_BF16()                                                                          \
  if (::geodesc::Bf16Unavailable(::geodesc::HostCpu()).empty())                                           \
  GTEST_SKIP() << "this CPU runs oneDNN bf16 (" << ::geodesc::HostCpu().Label()                           \
               << "); the refusal is tested where it cannot (ctest's cpu_fallback runs set GEODESC_CPU_DISABLE=all)"
