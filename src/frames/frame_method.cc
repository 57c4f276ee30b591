#include "frames/frame_method.h"

#include "util/error.h"

namespace geodesc {

namespace {
constexpr FrameMethod kAll[] = {FrameMethod::kDefault,    FrameMethod::kSift,       FrameMethod::kUpright,
                                FrameMethod::kBaumberg,   FrameMethod::kOriNet,     FrameMethod::kAffNet,
                                FrameMethod::kAffNetOriNet, FrameMethod::kOursOriNet, FrameMethod::kOursAffNet,
                                FrameMethod::kOurs};
}

const char* FrameMethodName(FrameMethod method) {
  switch (method) {
    case FrameMethod::kSift: return "sift";
    case FrameMethod::kUpright: return "upright";
    case FrameMethod::kBaumberg: return "baumberg";
    case FrameMethod::kOriNet: return "orinet";
    case FrameMethod::kAffNet: return "affnet";
    case FrameMethod::kAffNetOriNet: return "affnet+orinet";
    case FrameMethod::kOursOriNet: return "ours-orinet";
    case FrameMethod::kOursAffNet: return "ours-affnet";
    case FrameMethod::kOurs: return "ours";
    case FrameMethod::kDefault: return "default";
  }
  return "unknown";
}

std::string FrameMethodNames() {
  std::string names;
  const size_t n = sizeof(kAll) / sizeof(kAll[0]);
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) names += i + 1 == n ? " or " : ", ";
    names += FrameMethodName(kAll[i]);
  }
  return names;
}

bool IsValidFrameMethod(uint32_t value) { return value <= static_cast<uint32_t>(FrameMethod::kOurs); }

FrameMethod ParseFrameMethod(const std::string& name) {
  for (FrameMethod m : kAll)
    if (name == FrameMethodName(m)) return m;
  throw Error("unknown frames '" + name + "' (expected " + FrameMethodNames() + ")");
}

}  // namespace geodesc
