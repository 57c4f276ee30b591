// The body of the two COLMAP sparse model targets (sparse_binary_fuzz.cc,
// sparse_text_fuzz.cc): the input is the three model files joined by
// kPartSeparator, read in one format, then used as prepare uses a model.
#pragma once

#include "colmap/sparse_model.h"
#include "fuzz_support.h"

namespace geodesc::fuzz {

inline void FuzzSparseModel(const uint8_t* data, size_t size, colmap::ModelFormat format) {
  const bool binary = format == colmap::ModelFormat::kBinary;
  const std::string dir = ScratchDir();
  std::vector<std::string> parts = SplitParts(data, size, 3);
  const char* names[3] = {"cameras", "images", "points3D"};
  for (int i = 0; i < 3; ++i) {
    WriteBytes(dir + "/" + names[i] + (binary ? ".bin" : ".txt"), reinterpret_cast<const uint8_t*>(parts[i].data()),
               parts[i].size());
  }
  try {
    colmap::SparseModel m = colmap::ReadSparseModel(dir, format);
    // What prepare does with a model: camera centres and reprojections.
    for (const auto& [id, image] : m.images) {
      (void)colmap::CameraCenter(image);
      const auto& camera = m.cameras.at(image.camera_id);
      if (!colmap::CanProjectCameraModel(camera.model_id)) continue;
      for (const auto& p2 : image.points2D) {
        if (p2.point3D_id >= 0) (void)colmap::ProjectPoint(camera, image, m.points3D.at(p2.point3D_id).xyz);
      }
    }
  } catch (const Error&) {
  }
}

}  // namespace geodesc::fuzz
