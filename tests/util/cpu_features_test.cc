#include "util/cpu_features.h"

#include <gtest/gtest.h>

#include "support/error_of.h"

namespace geodesc {
namespace {

CpuFeatures Zen5Like() {
  CpuFeatures c;
  c.model = "test CPU";
  c.avx2 = c.fma = c.avx512f = c.avx512bw = c.avx512vl = c.avx512dq = c.avx512bf16 = true;
  return c;
}

TEST(CpuFeatures, DisableHidesNamedFeaturesAndGroups) {
  CpuFeatures c = DisableCpuFeatures(Zen5Like(), "avx512bf16");
  EXPECT_FALSE(c.avx512bf16);
  EXPECT_TRUE(c.avx512f);
  EXPECT_EQ(c.disabled, std::vector<std::string>{"avx512bf16"});
  c = DisableCpuFeatures(Zen5Like(), " avx512 ");
  EXPECT_FALSE(c.avx512f || c.avx512bw || c.avx512vl || c.avx512dq || c.avx512bf16);
  EXPECT_TRUE(c.avx2 && c.fma);
  EXPECT_EQ(c.disabled.size(), 5u);
  c = DisableCpuFeatures(Zen5Like(), "all");
  EXPECT_EQ(c.Flags(), "baseline x86-64-v2 only");
  EXPECT_NE(c.Label().find("GEODESC_CPU_DISABLE hides avx2"), std::string::npos) << c.Label();
  // Absent features are not listed as hidden.
  c = DisableCpuFeatures(Zen5Like(), "amx_bf16,");
  EXPECT_TRUE(c.disabled.empty());
  EXPECT_EQ(DisableCpuFeatures(Zen5Like(), "").Flags(), "avx2 fma avx512f avx512bw avx512vl avx512dq avx512bf16");
}

TEST(CpuFeatures, AnUnknownNameIsAnError) {
  const std::string e = testing::ErrorOf([] { DisableCpuFeatures(Zen5Like(), "avx512f,avx-512"); });
  EXPECT_NE(e.find("unknown CPU feature 'avx-512'"), std::string::npos) << e;
}

TEST(CpuFeatures, Bf16NeedsAvx512BwVlDqAndSaysWhatIsMissing) {
  EXPECT_EQ(Bf16Unavailable(Zen5Like()), "");
  CpuFeatures emulated = Zen5Like();
  emulated.avx512bf16 = false;  // Zen 4 without the extension, Skylake-X: oneDNN emulates bf16
  EXPECT_EQ(Bf16Unavailable(emulated), "");
  CpuFeatures zen2 = DisableCpuFeatures(Zen5Like(), "avx512");
  const std::string why = Bf16Unavailable(zen2);
  EXPECT_NE(why.find("lacks avx512bw avx512vl avx512dq"), std::string::npos) << why;
  EXPECT_NE(why.find("--precision fp32"), std::string::npos) << why;
  EXPECT_EQ(why.find('\n'), std::string::npos);
}

// The host as detected: consistent with itself, and with GEODESC_CPU_DISABLE
// (ctest runs the CPU-dependent tests a second time with it set to "all").
TEST(CpuFeatures, HostIsConsistent) {
  const CpuFeatures& host = HostCpu();
  const char* onednn = std::getenv("ONEDNN_MAX_CPU_ISA");
  std::printf("host CPU: %s; ONEDNN_MAX_CPU_ISA=%s\n", host.Label().c_str(), onednn ? onednn : "(unset)");
  EXPECT_FALSE(host.model.empty());
  if (host.avx512bw || host.avx512vl || host.avx512dq || host.avx512bf16) EXPECT_TRUE(host.avx512f);
  const CpuFeatures detected = DetectCpuFeatures();
  EXPECT_LE(host.avx512f, detected.avx512f);
  EXPECT_LE(host.avx512bf16, detected.avx512bf16);
  if (const char* d = std::getenv("GEODESC_CPU_DISABLE"); d && std::string(d) == "all") {
    EXPECT_FALSE(host.avx2 || host.avx512f || host.avx512bf16);
  }
}

}  // namespace
}  // namespace geodesc
