#include "matching/match_file.h"

#include <cmath>
#include <cstring>

#include "util/atomic_file.h"
#include "util/binary_io.h"
#include "util/checksum.h"
#include "util/error.h"

namespace geodesc {

namespace {
const char kMatchFileMagic[8] = {'G', 'D', 'M', 'T', 'C', 'H', '\0', '\1'};
constexpr size_t kMatchBytes = 12;
constexpr uint32_t kMaxNameBytes = 4096;

void PutName(ByteWriter* w, const std::string& name) {
  w->Put<uint32_t>(static_cast<uint32_t>(name.size()));
  w->Append(name.data(), name.size());
}

std::string GetName(ByteReader* r, const std::string& file) {
  uint32_t length = r->Get<uint32_t>();
  Check(length >= 1 && length <= kMaxNameBytes, file + ": implausible image name length " + std::to_string(length));
  const uint8_t* p = r->Skip(length);
  return std::string(reinterpret_cast<const char*>(p), length);
}
}  // namespace

void WriteMatchFile(const std::string& path, const std::vector<PairMatches>& pairs) {
  ByteWriter w;
  w.Append(kMatchFileMagic, sizeof(kMatchFileMagic));
  w.Put<uint32_t>(kMatchFileVersion);
  w.Put<uint32_t>(static_cast<uint32_t>(pairs.size()));
  for (const PairMatches& p : pairs) {
    Check(!p.name0.empty() && !p.name1.empty() && p.name0.size() <= kMaxNameBytes && p.name1.size() <= kMaxNameBytes,
          path + ": image names must be 1.." + std::to_string(kMaxNameBytes) + " bytes");
    PutName(&w, p.name0);
    PutName(&w, p.name1);
    w.Put<uint32_t>(static_cast<uint32_t>(p.matches.size()));
    for (const Match& m : p.matches) {
      w.Put(m.a);
      w.Put(m.b);
      w.Put(m.distance);
    }
  }
  w.Put(Fnv1a64(w.bytes().data(), w.size()));
  WriteFileAtomic(path, w.bytes().data(), w.size());
}

std::vector<PairMatches> ParseMatchFile(const uint8_t* data, size_t size, const std::string& name) {
  Check(size >= sizeof(kMatchFileMagic) + 16 && std::memcmp(data, kMatchFileMagic, sizeof(kMatchFileMagic)) == 0,
        name + ": not a geodesc match file");
  uint64_t stored;
  std::memcpy(&stored, data + size - 8, 8);
  Check(stored == Fnv1a64(data, size - 8), name + ": checksum mismatch (damaged file)");
  ByteReader r(data, size - 8, name);
  r.Skip(sizeof(kMatchFileMagic));
  uint32_t version = r.Get<uint32_t>();
  Check(version == kMatchFileVersion, name + ": match file version " + std::to_string(version) +
                                          ", this build reads version " + std::to_string(kMatchFileVersion));
  uint32_t count = r.Get<uint32_t>();
  std::vector<PairMatches> pairs;
  for (uint32_t i = 0; i < count; ++i) {
    PairMatches p;
    p.name0 = GetName(&r, name);
    p.name1 = GetName(&r, name);
    uint32_t m = r.Get<uint32_t>();
    r.Require(size_t{m} * kMatchBytes);
    p.matches.resize(m);
    for (Match& x : p.matches) {
      x.a = r.Get<uint32_t>();
      x.b = r.Get<uint32_t>();
      x.distance = r.Get<float>();
      Check(std::isfinite(x.distance) && x.distance >= 0,
            name + ": pair " + p.name0 + " " + p.name1 + " holds a non-finite or negative match distance");
    }
    pairs.push_back(std::move(p));
  }
  Check(r.remaining() == 0, name + ": " + std::to_string(r.remaining()) + " stray bytes after the last pair");
  return pairs;
}

std::vector<PairMatches> ReadMatchFile(const std::string& path) {
  std::vector<uint8_t> bytes = ReadFileBytes(path);
  return ParseMatchFile(bytes.data(), bytes.size(), path);
}

}  // namespace geodesc
