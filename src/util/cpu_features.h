// What this CPU can run, read at run time, so that one binary built for the
// portable x86-64-v2 baseline takes its fast paths only where they exist:
// AVX-512 gathers and lane-wise top-2 (patch sampler, matcher), oneDNN's bf16
// kernels (network, training). The AVX-512 kernels are compiled for their
// target with a function attribute (GEODESC_TARGET_AVX512), never the whole
// build: a whole-file -mavx512f would let the linker keep AVX-512 copies of
// inline functions that baseline code then calls.
//
// GEODESC_CPU_DISABLE hides features from the whole library, so that tests and
// users can force the portable fallbacks on a CPU that has the fast paths:
// a comma-separated list of names below (avx512f, avx512bf16, ...), "avx512"
// for every AVX-512 feature, or "all" for every optional one.
#pragma once

#include <string>
#include <vector>

// On a kernel that uses AVX-512F intrinsics; call it only where
// HasAvx512Kernels(HostCpu()).
#define GEODESC_TARGET_AVX512 __attribute__((target("avx512f")))

namespace geodesc {

struct CpuFeatures {
  std::string model;  // the brand string, "AMD EPYC 9B45" ("unknown" where cpuid has none)
  bool avx2 = false, fma = false;
  bool avx512f = false, avx512bw = false, avx512vl = false, avx512dq = false;
  bool avx512bf16 = false;  // native bf16 dot products (Zen 4+, Cooper Lake, Sapphire Rapids)
  bool amx_bf16 = false;    // AMX tiles (Sapphire Rapids+): oneDNN uses them for bf16 by itself
  std::vector<std::string> disabled;  // hidden by GEODESC_CPU_DISABLE

  // The optional features present, in a fixed order: "avx2 fma avx512f ...".
  std::string Flags() const;
  // "AMD EPYC 9B45 [avx2 fma avx512f ...]", plus what is disabled: the label of
  // every speed figure.
  std::string Label() const;
};

// This machine's features with GEODESC_CPU_DISABLE applied; read once.
const CpuFeatures& HostCpu();

// `detected` less the features named in `disable` (the GEODESC_CPU_DISABLE
// syntax); an unknown name is an error, so that a typo does not silently keep
// the fast path on.
CpuFeatures DisableCpuFeatures(CpuFeatures detected, const std::string& disable);

// The features the CPU reports, without any override.
CpuFeatures DetectCpuFeatures();

// The AVX-512 subset the hand-written kernels use (F only).
inline bool HasAvx512Kernels(const CpuFeatures& cpu) { return cpu.avx512f; }

// oneDNN's bf16 convolutions in LibTorch 1.13 need AVX512 BW + VL + DQ (they
// are emulated without AVX512_BF16, natively with it). Empty when they can
// run; otherwise the one-line reason naming what is missing.
std::string Bf16Unavailable(const CpuFeatures& cpu);

}  // namespace geodesc
