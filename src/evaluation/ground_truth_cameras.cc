#include "evaluation/ground_truth_cameras.h"

#include <Eigen/LU>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc {
namespace fs = std::filesystem;

GroundTruthCamera ReadStrechaCamera(const std::string& path) {
  std::ifstream in(path);
  Check(in.good(), path + ": cannot open camera file");
  double v[26];
  for (int i = 0; i < 26; ++i) {
    Check(static_cast<bool>(in >> v[i]), path + ": expected 26 numbers (K 3x3, distortion 3, R 3x3, C 3, width height), found " +
                                             std::to_string(i));
    Check(std::isfinite(v[i]), path + ": number " + std::to_string(i + 1) + " is not finite");
  }
  GroundTruthCamera c;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.K(r, k) = v[3 * r + k];
  Eigen::Matrix3d camera_to_world;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) camera_to_world(r, k) = v[12 + 3 * r + k];
  c.R_world_to_camera = camera_to_world.transpose();
  c.center = Eigen::Vector3d(v[21], v[22], v[23]);
  c.width = static_cast<int>(v[24]);
  c.height = static_cast<int>(v[25]);
  Check(c.width > 0 && c.height > 0, path + ": image size must be positive");
  const double det = camera_to_world.determinant();
  Check(std::abs(det - 1) < 1e-3 &&
            (camera_to_world.transpose() * camera_to_world - Eigen::Matrix3d::Identity()).norm() < 1e-3,
        path + ": rows 5-7 are not a rotation matrix");
  Check(c.K(0, 0) > 0 && c.K(1, 1) > 0, path + ": focal lengths must be positive");
  return c;
}

std::map<std::string, GroundTruthCamera> ReadStrechaCameras(const std::string& dir) {
  std::error_code ec;
  Check(fs::is_directory(dir, ec), dir + ": no such ground-truth camera folder");
  std::map<std::string, GroundTruthCamera> cameras;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const fs::path& p = entry.path();
    if (p.extension() != ".camera") continue;
    cameras[p.stem().string()] = ReadStrechaCamera(p.string());
  }
  Check(!cameras.empty(), dir + ": holds no .camera files");
  return cameras;
}

void WriteStrechaCamera(const GroundTruthCamera& c, const std::string& path) {
  std::ostringstream out;
  out.precision(17);
  for (int r = 0; r < 3; ++r) out << c.K(r, 0) << ' ' << c.K(r, 1) << ' ' << c.K(r, 2) << '\n';
  out << "0 0 0\n";
  const Eigen::Matrix3d camera_to_world = c.R_world_to_camera.transpose();
  for (int r = 0; r < 3; ++r)
    out << camera_to_world(r, 0) << ' ' << camera_to_world(r, 1) << ' ' << camera_to_world(r, 2) << '\n';
  out << c.center.x() << ' ' << c.center.y() << ' ' << c.center.z() << '\n' << c.width << ' ' << c.height << '\n';
  WriteFileAtomic(path, out.str());
}

}  // namespace geodesc
