// Mixed precision for training steps: with bf16, CPU autocast runs the
// convolutions (forward and backward) in bfloat16 while the weights, the
// optimiser state and the losses stay fp32. On a CPU with AVX512-BF16 a step
// is about 1.8x faster (`geodesc bench train` measures it); without that
// hardware oneDNN emulates bf16 and it may be slower than fp32. Validation and
// inference are not affected (network/descriptor_network.h has its own bf16
// inference path).
#pragma once

#include "network/descriptor_network.h"

namespace geodesc {

// Turns CPU bf16 autocast on for its lifetime when `p` is kBf16 (fp32: does
// nothing); restores the previous state when it ends.
class ScopedAutocast {
 public:
  explicit ScopedAutocast(Precision p);
  ~ScopedAutocast();
  ScopedAutocast(const ScopedAutocast&) = delete;
  ScopedAutocast& operator=(const ScopedAutocast&) = delete;

 private:
  bool was_enabled_;
  bool active_;
};

}  // namespace geodesc
