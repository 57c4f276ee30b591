#include "training/autocast.h"

#include <ATen/autocast_mode.h>

#include "util/error.h"

namespace geodesc {

ScopedAutocast::ScopedAutocast(Precision p)
    : was_enabled_(at::autocast::is_cpu_enabled()), active_(p == Precision::kBf16) {
  Check(p != Precision::kAuto, "training precision must be resolved to fp32 or bf16");
  if (!active_) return;
  at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
  at::autocast::set_cpu_enabled(true);
}

ScopedAutocast::~ScopedAutocast() {
  if (!active_) return;
  at::autocast::set_cpu_enabled(was_enabled_);
  // Autocast caches bf16 copies of the weights; the optimiser step makes them stale.
  if (!was_enabled_) at::autocast::clear_cache();
}

}  // namespace geodesc
