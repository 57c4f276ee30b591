#include "support/synthetic_scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "util/error.h"

namespace geodesc::testing {
namespace {

constexpr double kPlaneSize = 5.0;  // m: each plane spans [0, 5] x [0, 5]
constexpr int kTextureSize = 1024;  // texels across a plane (~205 per m)
// Plane k is coordinate axis kAxis[k] = 0; its texture uses the other two.
constexpr int kAxis[3] = {1, 0, 2};  // floor y = 0, wall x = 0, wall z = 0
constexpr int kU[3] = {0, 2, 0};
constexpr int kV[3] = {2, 1, 1};
constexpr float kShading[3] = {0.85f, 1.0f, 0.92f};  // as if lit from one side

// Random multi-scale texture: smoothed value noise over several octaves, then
// many painted discs and ellipses from large to small, so that blobs exist at
// every scale a detector looks at and every neighbourhood is distinctive.
cv::Mat MakeTexture(uint32_t seed) {
  cv::RNG rng(seed);
  // Octaves are summed coarse to fine, upsampling the running sum each time,
  // which costs about one full-size resize instead of one per octave.
  cv::Mat noise(8, 8, CV_32F);
  rng.fill(noise, cv::RNG::UNIFORM, -40.0, 40.0);
  for (int cells = 16; cells <= 256; cells *= 2) {
    cv::resize(noise, noise, cv::Size(cells, cells), 0, 0, cv::INTER_CUBIC);
    cv::Mat octave(cells, cells, CV_32F);
    const double amplitude = 40.0 / std::sqrt(cells / 8.0);
    rng.fill(octave, cv::RNG::UNIFORM, -amplitude, amplitude);
    noise += octave;
  }
  cv::Mat texture;
  cv::resize(noise, texture, cv::Size(kTextureSize, kTextureSize), 0, 0, cv::INTER_CUBIC);
  texture += 128;
  const int num_blobs = 2500;
  std::vector<double> radii(num_blobs);
  for (double& r : radii) r = std::exp(rng.uniform(std::log(2.0), std::log(45.0)));
  std::sort(radii.begin(), radii.end(), std::greater<double>());
  for (double r : radii) {
    const cv::Point2f centre(rng.uniform(0.f, float(kTextureSize)),
                             rng.uniform(0.f, float(kTextureSize)));
    const cv::Size2f axes(float(r), float(r * rng.uniform(0.5, 1.0)));
    const float angle = rng.uniform(0.f, 180.f);
    cv::ellipse(texture, cv::RotatedRect(centre, axes * 2.f, angle),
                cv::Scalar(rng.uniform(10, 245)), cv::FILLED, cv::LINE_AA);
  }
  // Against aliasing when a pixel covers more than a texel.
  cv::GaussianBlur(texture, texture, cv::Size(), 0.8);
  return texture;
}

float Bilinear(const cv::Mat& texture, double u, double v) {
  const double x = std::clamp(u, 0.0, double(texture.cols - 1) - 1e-9);
  const double y = std::clamp(v, 0.0, double(texture.rows - 1) - 1e-9);
  const int x0 = int(x), y0 = int(y);
  const float fx = float(x - x0), fy = float(y - y0);
  const float* r0 = texture.ptr<float>(y0);
  const float* r1 = texture.ptr<float>(y0 + 1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) +
         fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

// Nearest plane hit by the ray origin + s * dir (s > 0): plane index and point.
bool Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, int* plane,
               Eigen::Vector3d* hit) {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const int a = kAxis[k];
    if (std::abs(dir(a)) < 1e-12) continue;
    const double s = -origin(a) / dir(a);
    if (s <= 1e-9 || s >= best) continue;
    const Eigen::Vector3d p = origin + s * dir;
    if (p(kU[k]) < 0 || p(kU[k]) > kPlaneSize || p(kV[k]) < 0 || p(kV[k]) > kPlaneSize) continue;
    best = s;
    *plane = k;
    *hit = p;
  }
  return std::isfinite(best);
}

SyntheticView MakeView(const SyntheticSceneOptions& o, int index) {
  const double span = o.arc_degrees * M_PI / 180;
  const double azimuth =
      M_PI / 4 + (o.num_views > 1 ? (index / double(o.num_views - 1) - 0.5) * span : 0.0);
  const Eigen::Vector3d centre(o.radius * std::cos(azimuth), o.camera_height,
                               o.radius * std::sin(azimuth));
  const Eigen::Vector3d target(0.5, 1.0, 0.5);
  // x right, y down, z forward.
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitY()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  SyntheticView view;
  char name[32];
  std::snprintf(name, sizeof(name), "view_%02d.png", index);
  view.name = name;
  view.R.row(0) = x.transpose();
  view.R.row(1) = y.transpose();
  view.R.row(2) = z.transpose();
  view.t = -view.R * centre;
  view.K << o.focal, 0, (o.width - 1) / 2.0, 0, o.focal, (o.height - 1) / 2.0, 0, 0, 1;
  return view;
}

}  // namespace

SyntheticScene RenderRoomCorner(const SyntheticSceneOptions& options) {
  Check(
      options.num_views > 0 && options.width > 0 && options.height > 0 && options.supersampling > 0,
      "RenderRoomCorner: invalid options");
  SyntheticScene scene;
  scene.options = options;
  for (int k = 0; k < 3; ++k) scene.textures.push_back(MakeTexture(options.seed * 3 + k));
  const double texels_per_m = kTextureSize / kPlaneSize;
  const int ss = options.supersampling;
  for (int index = 0; index < options.num_views; ++index) {
    SyntheticView view = MakeView(options, index);
    const Eigen::Matrix3d to_world = view.R.transpose() * view.K.inverse();
    const Eigen::Vector3d origin = view.Center();
    view.image.create(options.height, options.width, CV_8UC1);
    const float norm = 1.0f / float(ss * ss);
    for (int row = 0; row < options.height; ++row) {
      uint8_t* out = view.image.ptr<uint8_t>(row);
      for (int col = 0; col < options.width; ++col) {
        float sum = 0;
        for (int sy = 0; sy < ss; ++sy) {
          for (int sx = 0; sx < ss; ++sx) {
            const Eigen::Vector3d pixel(col + (sx + 0.5) / ss - 0.5, row + (sy + 0.5) / ss - 0.5,
                                        1);
            int plane = 0;
            Eigen::Vector3d hit;
            if (!Intersect(origin, to_world * pixel, &plane, &hit))
              continue;  // black beyond the walls
            sum += kShading[plane] * Bilinear(scene.textures[plane], hit(kU[plane]) * texels_per_m,
                                              hit(kV[plane]) * texels_per_m);
          }
        }
        out[col] = cv::saturate_cast<uint8_t>(sum * norm);
      }
    }
    scene.views.push_back(std::move(view));
  }
  return scene;
}

void WriteSceneImages(const SyntheticScene& scene, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  Check(std::filesystem::is_directory(dir, ec), dir + ": cannot create image directory");
  for (const SyntheticView& view : scene.views) {
    const std::string path = (std::filesystem::path(dir) / view.name).string();
    Check(cv::imwrite(path, view.image), path + ": cannot write image");
  }
}

std::optional<Eigen::Vector3d> RayCast(const SyntheticScene& scene, int view,
                                       const Eigen::Vector2d& pixel) {
  Check(view >= 0 && view < static_cast<int>(scene.views.size()),
        "RayCast: no view " + std::to_string(view));
  const SyntheticView& v = scene.views[static_cast<size_t>(view)];
  const Eigen::Vector3d dir =
      v.R.transpose() * v.K.inverse() * Eigen::Vector3d(pixel.x(), pixel.y(), 1);
  int plane = 0;
  Eigen::Vector3d hit;
  if (!Intersect(v.Center(), dir, &plane, &hit)) return std::nullopt;
  return hit;
}

}  // namespace geodesc::testing
