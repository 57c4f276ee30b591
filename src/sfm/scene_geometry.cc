#include "sfm/scene_geometry.h"

#include <string>

#include "util/error.h"

namespace geodesc {

void CheckSceneGeometry(const SceneGeometry& scene, const char* what) {
  const std::string prefix = std::string(what) + ": ";
  const int num_cameras = static_cast<int>(scene.cameras.size());
  for (int c = 0; c < num_cameras; ++c) {
    const ViewCamera& cam = scene.cameras[c];
    Check(cam.R.allFinite() && cam.t.allFinite() && cam.K.allFinite(),
          prefix + "camera " + std::to_string(c) + " has a non-finite pose or intrinsics");
  }
  for (size_t p = 0; p < scene.points.size(); ++p) {
    const ScenePoint& point = scene.points[p];
    Check(point.xyz.allFinite(), prefix + "point " + std::to_string(p) + " has non-finite coordinates");
    for (const Observation& obs : point.track) {
      Check(obs.image >= 0 && obs.image < num_cameras,
            prefix + "point " + std::to_string(p) + " is observed in image " +
                std::to_string(obs.image) + " but there are " + std::to_string(num_cameras) +
                " cameras");
    }
  }
}

void CheckKeepMask(const SceneGeometry& scene, const std::vector<bool>& keep, const char* what) {
  Check(keep.empty() || keep.size() == scene.points.size(),
        std::string(what) + ": keep mask has " + std::to_string(keep.size()) + " entries for " +
            std::to_string(scene.points.size()) + " points");
}

}  // namespace geodesc
