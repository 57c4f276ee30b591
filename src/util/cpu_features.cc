#include "util/cpu_features.h"

#include <cpuid.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "util/error.h"

namespace geodesc {
namespace {

struct Feature {
  const char* name;
  bool CpuFeatures::*flag;
  bool avx512;
};

const Feature kFeatures[] = {
    {"avx2", &CpuFeatures::avx2, false},          {"fma", &CpuFeatures::fma, false},
    {"avx512f", &CpuFeatures::avx512f, true},     {"avx512bw", &CpuFeatures::avx512bw, true},
    {"avx512vl", &CpuFeatures::avx512vl, true},   {"avx512dq", &CpuFeatures::avx512dq, true},
    {"avx512bf16", &CpuFeatures::avx512bf16, true}, {"amx_bf16", &CpuFeatures::amx_bf16, false},
};

std::string BrandString() {
  unsigned a, b, c, d;
  if (__get_cpuid(0x80000000u, &a, &b, &c, &d) == 0 || a < 0x80000004u) return "unknown";
  char brand[49] = {};
  for (unsigned leaf = 0; leaf < 3; ++leaf) {
    __get_cpuid(0x80000002u + leaf, &a, &b, &c, &d);
    std::memcpy(brand + 16 * leaf, &a, 4);
    std::memcpy(brand + 16 * leaf + 4, &b, 4);
    std::memcpy(brand + 16 * leaf + 8, &c, 4);
    std::memcpy(brand + 16 * leaf + 12, &d, 4);
  }
  std::string s(brand);
  s.erase(0, s.find_first_not_of(' '));
  s.erase(s.find_last_not_of(' ') + 1);
  return s.empty() ? "unknown" : s;
}

// CPUID leaf 7 sub-leaf 1 EAX bit 5 (AVX512_BF16) and leaf 7 EDX bit 22
// (AMX-BF16), with the OS's consent to save the wider register state: GCC 12's
// __builtin_cpu_supports knows "avx512bf16" but not AMX.
bool AmxBf16() {
  unsigned a, b, c, d;
  if (!__get_cpuid_count(7, 0, &a, &b, &c, &d) || !(d & (1u << 22))) return false;
  unsigned lo, hi;
  if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & (1u << 27))) return false;  // OSXSAVE
  __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (lo & 0x60000u) == 0x60000u;  // XTILECFG and XTILEDATA enabled
}

}  // namespace

std::string CpuFeatures::Flags() const {
  std::string s;
  for (const Feature& f : kFeatures) {
    if (this->*f.flag) s += (s.empty() ? "" : " ") + std::string(f.name);
  }
  return s.empty() ? "baseline x86-64-v2 only" : s;
}

std::string CpuFeatures::Label() const {
  std::string s = model + " [" + Flags() + "]";
  if (!disabled.empty()) {
    s += " (GEODESC_CPU_DISABLE hides";
    for (const std::string& d : disabled) s += " " + d;
    s += ")";
  }
  return s;
}

CpuFeatures DetectCpuFeatures() {
  __builtin_cpu_init();
  CpuFeatures cpu;
  cpu.model = BrandString();
  cpu.avx2 = __builtin_cpu_supports("avx2");
  cpu.fma = __builtin_cpu_supports("fma");
  cpu.avx512f = __builtin_cpu_supports("avx512f");
  cpu.avx512bw = __builtin_cpu_supports("avx512bw");
  cpu.avx512vl = __builtin_cpu_supports("avx512vl");
  cpu.avx512dq = __builtin_cpu_supports("avx512dq");
  cpu.avx512bf16 = __builtin_cpu_supports("avx512bf16");
  cpu.amx_bf16 = AmxBf16();
  return cpu;
}

CpuFeatures DisableCpuFeatures(CpuFeatures cpu, const std::string& disable) {
  std::stringstream list(disable);
  std::string name;
  while (std::getline(list, name, ',')) {
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    if (name.empty()) continue;
    bool known = false;
    for (const Feature& f : kFeatures) {
      if (name == "all" || name == f.name || (name == "avx512" && f.avx512)) {
        known = true;
        if (cpu.*f.flag && std::find(cpu.disabled.begin(), cpu.disabled.end(), f.name) == cpu.disabled.end())
          cpu.disabled.push_back(f.name);
        cpu.*f.flag = false;
      }
    }
    Check(known, "GEODESC_CPU_DISABLE: unknown CPU feature '" + name +
                     "' (expected all, avx512, avx2, fma, avx512f, avx512bw, avx512vl, avx512dq, avx512bf16, amx_bf16)");
  }
  return cpu;
}

const CpuFeatures& HostCpu() {
  static const CpuFeatures cpu = [] {
    const char* disable = std::getenv("GEODESC_CPU_DISABLE");
    return DisableCpuFeatures(DetectCpuFeatures(), disable ? disable : "");
  }();
  return cpu;
}

std::string Bf16Unavailable(const CpuFeatures& cpu) {
  std::string missing;
  bool hidden = false;
  for (const Feature& f : kFeatures) {
    const std::string name = f.name;
    if ((name == "avx512bw" || name == "avx512vl" || name == "avx512dq") && !(cpu.*f.flag)) {
      missing += " " + name;
      hidden |= std::find(cpu.disabled.begin(), cpu.disabled.end(), name) != cpu.disabled.end();
    }
  }
  if (missing.empty()) return "";
  return "precision bf16 needs a CPU with AVX-512 (avx512bw, avx512vl, avx512dq) for oneDNN's bf16 kernels; "
         "this one (" + cpu.model + ") lacks" + missing + (hidden ? " (hidden by GEODESC_CPU_DISABLE)" : "") +
         ": use --precision fp32 or auto";
}

}  // namespace geodesc
