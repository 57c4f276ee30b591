#include "network/model_file.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "features/patch_sampler.h"
#include "util/atomic_file.h"
#include "util/binary_io.h"
#include "util/checksum.h"
#include "util/error.h"
#include "util/json_number.h"
#include "util/shipped_files.h"

namespace geodesc {
namespace fs = std::filesystem;

namespace {

const char kModelFileMagic[8] = {'G', 'D', 'M', 'O', 'D', 'E', 'L', '\x1a'};

// IEEE half <-> float, round to nearest even; enough for weights.
uint16_t FloatToHalf(float f) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  uint32_t sign = (x >> 16) & 0x8000u;
  int32_t exp = static_cast<int32_t>((x >> 23) & 0xff) - 127 + 15;
  uint32_t mant = x & 0x7fffffu;
  if (((x >> 23) & 0xff) == 0xff) return static_cast<uint16_t>(sign | 0x7c00u | (mant ? 0x200u : 0));
  if (exp >= 31) return static_cast<uint16_t>(sign | 0x7c00u);  // overflow -> inf
  if (exp <= 0) {
    if (exp < -10) return static_cast<uint16_t>(sign);
    mant |= 0x800000u;
    uint32_t shift = static_cast<uint32_t>(14 - exp);
    uint32_t half = mant >> shift;
    uint32_t rem = mant & ((1u << shift) - 1), mid = 1u << (shift - 1);
    if (rem > mid || (rem == mid && (half & 1))) ++half;
    return static_cast<uint16_t>(sign | half);
  }
  uint32_t half = sign | (static_cast<uint32_t>(exp) << 10) | (mant >> 13);
  uint32_t rem = mant & 0x1fffu;
  if (rem > 0x1000u || (rem == 0x1000u && (half & 1))) ++half;
  return static_cast<uint16_t>(half);
}

float HalfToFloat(uint16_t h) {
  uint32_t sign = (h & 0x8000u) << 16, exp = (h >> 10) & 0x1f, mant = h & 0x3ffu, x;
  if (exp == 0) {
    if (mant == 0) {
      x = sign;
    } else {
      int e = -1;
      do { ++e; mant <<= 1; } while (!(mant & 0x400u));
      x = sign | (static_cast<uint32_t>(127 - 15 - e) << 23) | ((mant & 0x3ffu) << 13);
    }
  } else if (exp == 31) {
    x = sign | 0x7f800000u | (mant << 13);
  } else {
    x = sign | ((exp + 127 - 15) << 23) | (mant << 13);
  }
  float f;
  std::memcpy(&f, &x, 4);
  return f;
}

bool IsStatistic(const std::string& name) {
  return name.find("running_") != std::string::npos;
}

}  // namespace

int64_t TensorData::numel() const {
  int64_t n = 1;
  for (int64_t s : shape) n *= s;
  return n;
}

std::string ModelFile::name() const { return card.value("name", std::string()); }

int ModelFile::steps() const { return card.value("steps", 0); }

float ModelFile::matching_ratio() const {
  auto it = card.find("matching_ratio");
  if (it == card.end() || !it->is_number()) return 0.0f;
  const double r = it->get<double>();
  return std::isfinite(r) && r > 0 && r < 1 ? static_cast<float>(r) : 0.0f;
}

std::map<std::string, std::vector<int64_t>> L2NetTensorShapes() {
  const int64_t in[6] = {1, 32, 32, 64, 64, 128}, out[6] = {32, 32, 64, 64, 128, 128};
  std::map<std::string, std::vector<int64_t>> shapes;
  for (int i = 0; i < 6; ++i) {
    std::string l = std::to_string(i);
    shapes["conv" + l + ".weight"] = {out[i], in[i], 3, 3};
    shapes["bn" + l + ".running_mean"] = {out[i]};
    shapes["bn" + l + ".running_var"] = {out[i]};
  }
  shapes["conv6.weight"] = {128, 128, 8, 8};
  return shapes;
}

void ValidateL2Net(const ModelFile& model, const std::string& name) {
  Check(model.architecture == kL2NetArchitecture,
        name + ": unsupported architecture '" + model.architecture + "' (this build knows " +
            kL2NetArchitecture + ")");
  Check(model.patch_size == 32, name + ": patch size " + std::to_string(model.patch_size) + ", expected 32");
  Check(model.descriptor_dim == 128, name + ": descriptor dimension must be 128");
  Check(model.window_k > 0 && std::isfinite(model.window_k), name + ": invalid window_k");
  Check(model.level_blur > 0 && model.level_blur <= 4, name + ": invalid level_blur");
  auto shapes = L2NetTensorShapes();
  for (const auto& [tensor, shape] : shapes) {
    auto it = model.tensors.find(tensor);
    Check(it != model.tensors.end(), name + ": missing tensor " + tensor);
    Check(it->second.shape == shape, name + ": tensor " + tensor + " has the wrong shape");
    // The message is built only on failure: Check() would build it for each
    // of the 1.3M weights (clang-tidy performance-inefficient-string-concatenation).
    for (float v : it->second.values)
      if (!std::isfinite(v)) throw Error(name + ": tensor " + tensor + " holds NaN or infinite values");
  }
  for (const auto& [tensor, data] : model.tensors)
    Check(shapes.count(tensor) == 1, name + ": unexpected tensor " + tensor);
  for (int i = 0; i < 6; ++i) {
    for (float v : model.tensors.at("bn" + std::to_string(i) + ".running_var").values)
      if (!(v >= 0)) throw Error(name + ": negative BatchNorm variance");
  }
}

void WriteModelFile(const std::string& path, const ModelFile& model, bool half) {
  nlohmann::json header;
  header["architecture"] = model.architecture;
  header["patch_size"] = model.patch_size;
  header["window_k"] = model.window_k;
  // Only where it differs from the default, so that files written before the
  // field existed come out byte for byte (and keep their ids) when rewritten.
  if (model.level_blur != 1.0) header["level_blur"] = model.level_blur;
  header["standardization"] = model.standardization;
  header["descriptor_dim"] = model.descriptor_dim;
  header["card"] = model.card;
  ByteWriter blob;
  nlohmann::json tensors = nlohmann::json::array();
  for (const auto& [name, t] : model.tensors) {
    Check(static_cast<int64_t>(t.values.size()) == t.numel(), path + ": tensor " + name + " size mismatch");
    bool as_half = half && !IsStatistic(name);
    size_t offset = blob.size();
    for (float v : t.values) {
      if (as_half) blob.Put(FloatToHalf(v)); else blob.Put(v);
    }
    tensors.push_back({{"name", name}, {"shape", t.shape}, {"dtype", as_half ? "f16" : "f32"},
                       {"offset", offset}, {"bytes", blob.size() - offset}});
  }
  header["tensors"] = tensors;
  std::string json = header.dump(1);
  ByteWriter w;
  w.Append(kModelFileMagic, 8);
  w.Put<uint32_t>(kModelFileVersion);
  w.Put<uint32_t>(static_cast<uint32_t>(json.size()));
  w.Append(json.data(), json.size());
  w.PadTo((w.size() + 63) / 64 * 64);
  w.Append(blob.bytes().data(), blob.size());
  uint64_t sum = Fnv1a64(w.bytes().data(), w.size());
  w.Put(sum);
  WriteFileAtomic(path, w.bytes().data(), w.size());
}

ModelFile ParseModelFile(const uint8_t* data, size_t size, const std::string& name) {
  Check(size >= 24, name + ": not a geodesc model file (too short)");
  Check(std::memcmp(data, kModelFileMagic, 8) == 0, name + ": not a geodesc model file (bad magic)");
  ByteReader r(data, size - 8, name);
  r.Skip(8);
  uint32_t version = r.Get<uint32_t>();
  Check(version == kModelFileVersion, name + ": model file version " + std::to_string(version) +
                                          ", this build reads version " + std::to_string(kModelFileVersion));
  uint32_t json_bytes = r.Get<uint32_t>();
  r.Require(json_bytes);
  uint64_t stored;
  std::memcpy(&stored, data + size - 8, 8);
  uint64_t actual = Fnv1a64(data, size - 8);
  Check(stored == actual, name + ": checksum mismatch (truncated or damaged model file)");
  const char* json_text = reinterpret_cast<const char*>(r.Skip(json_bytes));
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(json_text, json_text + json_bytes);
  } catch (const std::exception& e) {
    throw Error(name + ": malformed model header (" + e.what() + ")");
  }
  const size_t blob_start = (r.pos() + 63) / 64 * 64;
  r.Seek(blob_start);
  const size_t blob_size = r.remaining();
  const uint8_t* blob = data + blob_start;
  ModelFile model;
  try {
    model.architecture = header.at("architecture").get<std::string>();
    model.patch_size = JsonInteger<int>(header.at("patch_size"), name + ": patch_size");
    model.window_k = header.at("window_k").get<double>();
    model.level_blur = header.value("level_blur", 1.0);
    model.standardization = header.value("standardization", model.standardization);
    model.descriptor_dim = JsonInteger<int>(header.at("descriptor_dim"), name + ": descriptor_dim");
    model.card = header.value("card", nlohmann::json::object());
    for (const auto& t : header.at("tensors")) {
      TensorData td;
      Check(t.at("shape").is_array(), name + ": tensor shape must be an array");
      for (const auto& s : t.at("shape")) td.shape.push_back(JsonInteger<int64_t>(s, name + ": tensor shape"));
      std::string dtype = t.at("dtype").get<std::string>();
      const size_t offset = JsonInteger<size_t>(t.at("offset"), name + ": tensor offset");
      const size_t bytes = JsonInteger<size_t>(t.at("bytes"), name + ": tensor bytes");
      Check(dtype == "f32" || dtype == "f16", name + ": unknown tensor dtype " + dtype);
      int64_t n = 1;
      for (int64_t s : td.shape) {
        Check(s > 0 && s < (1 << 20) && n < (int64_t{1} << 28), name + ": implausible tensor shape");
        n *= s;
      }
      size_t elem = dtype == "f16" ? 2 : 4;
      if (elem == 2) model.stored_half = true;
      Check(bytes == static_cast<size_t>(n) * elem, name + ": tensor byte count does not match its shape");
      Check(offset <= blob_size && bytes <= blob_size - offset, name + ": tensor data beyond end of file");
      td.values.resize(static_cast<size_t>(n));
      const uint8_t* p = blob + offset;
      for (int64_t i = 0; i < n; ++i) {
        if (elem == 2) {
          uint16_t h;
          std::memcpy(&h, p + 2 * i, 2);
          td.values[static_cast<size_t>(i)] = HalfToFloat(h);
        } else {
          std::memcpy(&td.values[static_cast<size_t>(i)], p + 4 * i, 4);
        }
      }
      model.tensors[t.at("name").get<std::string>()] = std::move(td);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(name + ": malformed model header (" + e.what() + ")");
  }
  model.id = ModelIdFromChecksum(actual);
  return model;
}

std::string ModelIdFromChecksum(uint64_t checksum) {
  // Always 16 digits: results and reports name a model by the id's first 8 characters.
  std::ostringstream id;
  id << std::hex << std::setw(16) << std::setfill('0') << checksum;
  return id.str();
}

ModelFile ReadModelFile(const std::string& path) {
  std::vector<uint8_t> bytes = ReadFileBytes(path);
  return ParseModelFile(bytes.data(), bytes.size(), path);
}

std::string DefaultModelPath() {
  if (const char* env = std::getenv("GEODESC_MODEL")) {
    std::error_code ec;
    if (fs::exists(env, ec)) return env;
  }
  return FindShippedFile("models/geodesc.gdm");
}

double DefaultModelWindowK() {
  const std::string path = DefaultModelPath();
  return path.empty() ? kReferenceWindowK : ReadModelFile(path).window_k;
}

std::vector<std::pair<std::string, double>> ConvWeightScales(const ModelFile& model) {
  std::vector<std::pair<std::string, double>> out;
  for (int i = 0;; ++i) {
    auto it = model.tensors.find("conv" + std::to_string(i) + ".weight");
    if (it == model.tensors.end()) break;
    const TensorData& w = it->second;
    Check(w.shape.size() == 4 && !w.values.empty(), "conv" + std::to_string(i) + ".weight: not a 4-d conv weight");
    double sum = 0;
    for (float v : w.values) sum += static_cast<double>(v) * v;
    const double fan_in = static_cast<double>(w.shape[1] * w.shape[2] * w.shape[3]);
    out.emplace_back("conv" + std::to_string(i), std::sqrt(sum / static_cast<double>(w.values.size())) * std::sqrt(3 * fan_in));
  }
  return out;
}

}  // namespace geodesc
