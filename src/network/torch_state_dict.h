// PyTorch state dicts in torch.save's legacy format (PyTorch < 1.6, and later
// ones with _use_new_zipfile_serialization=False), read without LibTorch or
// Python. LibTorch's torch::pickle_load reads only the zip format, and the
// published TFeat weights are legacy files. The format is five pickles (magic
// number, protocol version 1001, system info, the object, the storage keys)
// followed by each storage as an int64 element count and its raw data.
//
// The reader runs a small pickle machine (protocol 2 opcodes, as torch.save
// writes them) that builds plain values and understands exactly three
// callables: collections.OrderedDict, torch._utils._rebuild_tensor(_v2), and
// float32 storages (torch.FloatStorage). Anything else is an error naming it.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace geodesc {

struct StateDictTensor {
  std::vector<int64_t> shape;
  std::vector<float> values;  // row-major (contiguous), whatever the stored strides
};
using StateDict = std::map<std::string, StateDictTensor>;

// Whether `data` starts like a legacy torch.save file (a protocol-2 pickle of
// torch.save's magic number).
bool IsLegacyTorchFile(const uint8_t* data, size_t size);

// A training checkpoint, a dict whose "state_dict" entry is the state dict (as
// {"epoch": N, "state_dict": {...}}), gives that state dict; its other entries
// are ignored. Throws Error ("<name>: ...", one line) on anything malformed or
// unsupported.
StateDict ParseLegacyTorchStateDict(const uint8_t* data, size_t size, const std::string& name);

// The same format, written (contiguous tensors, keys in map order): float32,
// or float16 with `half` (torch.HalfStorage; the reader widens it to float),
// for weights committed at half the size.
std::vector<uint8_t> LegacyTorchStateDictBytes(const StateDict& tensors, bool half = false);

}  // namespace geodesc
