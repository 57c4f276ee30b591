// The COLMAP database reader: the input is the SQLite file; everything a
// reader of a COLMAP database does is done once (bounded).
#include <filesystem>

#include "colmap/database.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace c = geodesc::colmap;
  const std::string path = geodesc::fuzz::ScratchDir() + "/database.db";
  std::error_code ec;
  for (const char* suffix : {"-wal", "-shm", "-journal"}) std::filesystem::remove(path + suffix, ec);
  geodesc::fuzz::WriteBytes(path, data, size);
  try {
    c::Database db = c::Database::Open(path, true);
    db.SetBusyTimeout(0);
    (void)db.ReadCameras();
    std::vector<c::DatabaseImage> images = db.ReadImages();
    for (size_t i = 0; i < images.size() && i < 16; ++i) {
      (void)db.FindImage(images[i].name);
      (void)db.ReadKeypoints(images[i].image_id);
      (void)db.ReadDescriptors(images[i].image_id);
    }
    std::vector<c::ImagePairInfo> pairs = db.ListMatchedPairs();
    for (size_t i = 0; i < pairs.size() && i < 16; ++i) {
      (void)db.ReadMatches(pairs[i].image_id1, pairs[i].image_id2);
      (void)db.ReadMatches(pairs[i].image_id2, pairs[i].image_id1);
    }
    std::vector<c::ImagePairInfo> geometries = db.ListTwoViewGeometries();
    for (size_t i = 0; i < geometries.size() && i < 16; ++i)
      (void)db.ReadTwoViewGeometry(geometries[i].image_id2, geometries[i].image_id1);
    for (auto t : {c::DatabaseTable::kCameras, c::DatabaseTable::kImages, c::DatabaseTable::kKeypoints,
                   c::DatabaseTable::kDescriptors, c::DatabaseTable::kMatches, c::DatabaseTable::kTwoViewGeometries})
      (void)db.NumRows(t);
    (void)db.NumVerifiedImagePairs();
  } catch (const geodesc::Error&) {
  }
  return 0;
}
