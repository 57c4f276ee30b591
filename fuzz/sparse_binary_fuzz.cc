// COLMAP sparse model reader, binary format: the input is cameras.bin,
// images.bin and points3D.bin joined by kPartSeparator.
#include "colmap/sparse_model.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string dir = geodesc::fuzz::ScratchDir();
  std::vector<std::string> parts = geodesc::fuzz::SplitParts(data, size, 3);
  const char* names[3] = {"cameras.bin", "images.bin", "points3D.bin"};
  for (int i = 0; i < 3; ++i) {
    geodesc::fuzz::WriteBytes(dir + "/" + names[i], reinterpret_cast<const uint8_t*>(parts[i].data()),
                              parts[i].size());
  }
  try {
    geodesc::colmap::SparseModel m = geodesc::colmap::ReadSparseModel(dir, geodesc::colmap::ModelFormat::kBinary);
    // What prepare does with a model: camera centres and reprojections.
    for (const auto& [id, image] : m.images) {
      (void)geodesc::colmap::CameraCenter(image);
      const auto& camera = m.cameras.at(image.camera_id);
      if (!geodesc::colmap::CanProjectCameraModel(camera.model_id)) continue;
      for (const auto& p2 : image.points2D) {
        if (p2.point3D_id >= 0) (void)geodesc::colmap::ProjectPoint(camera, image, m.points3D.at(p2.point3D_id).xyz);
      }
    }
  } catch (const geodesc::Error&) {
  }
  return 0;
}
