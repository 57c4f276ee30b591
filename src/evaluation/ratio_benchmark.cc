#include "evaluation/ratio_benchmark.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "evaluation/epipolar_ground_truth.h"
#include "evaluation/ground_truth_cameras.h"
#include "evaluation/homography_benchmark.h"
#include "evaluation/sfm_pair_ground_truth.h"
#include "image/image_io.h"
#include "matching/homography_io.h"
#include "util/error.h"

namespace geodesc {
namespace fs = std::filesystem;
namespace {

void Append(RatioDataSet* to, const std::vector<RatioSample>& from) {
  to->samples.insert(to->samples.end(), from.begin(), from.end());
  ++to->image_pairs;
}

// Samples of a pair with a ground-truth homography a -> b.
std::vector<RatioSample> HomographySamples(const FeatureSet& a, const FeatureSet& b, const cv::Mat& H, double px) {
  const double t2 = px * px;
  auto judge = [&](size_t i, size_t j) {
    const cv::Point2d p = ApplyHomography(H, a.keypoints[i].x, a.keypoints[i].y);
    if (!(p.x >= 0 && p.y >= 0 && p.x <= b.image_width - 1 && p.y <= b.image_height - 1)) return -1;
    const double dx = p.x - b.keypoints[j].x, dy = p.y - b.keypoints[j].y;
    return dx * dx + dy * dy <= t2 ? 1 : 0;
  };
  return CollectRatioSamples(a, b, judge);
}

}  // namespace

std::map<std::string, RatioDataSet> CollectRatioBenchmark(const RatioBenchmarkOptions& options,
                                                          const Describe& describe,
                                                          const ProgressCallback& progress) {
  Check(!options.oxford_root.empty() || !options.strecha_scenes.empty() || !options.synthetic_images.empty() ||
            !options.sfm_scenes.empty(),
        "ratio benchmark: no data sets given");
  Check(options.sfm_pairs >= 1 && options.sfm_min_shared >= 1,
        "ratio benchmark: SfM pairs and shared points must be at least 1");
  Check(options.synthetic_warps >= 1 && options.synthetic_warps <= 100, "ratio benchmark: warps must be in [1, 100]");
  options.synthetic_warp.Check();
  std::vector<std::string> oxford;
  if (!options.oxford_root.empty())
    for (const std::string& name : ListOxfordSequences(options.oxford_root))
      oxford.push_back((fs::path(options.oxford_root) / name).string());
  struct Scene {
    std::string name;
    std::vector<std::string> images;
    std::map<std::string, GroundTruthCamera> cameras;
  };
  std::vector<Scene> scenes;
  for (const std::string& dir : options.strecha_scenes) {
    Scene s;
    s.name = fs::path(dir).filename().string();
    s.cameras = ReadStrechaCameras((fs::path(dir) / "gt_dense_cameras").string());
    for (const auto& [name, cam] : s.cameras) {
      const fs::path img = fs::path(dir) / "images" / name;
      Check(fs::exists(img), img.string() + ": image of a ground-truth camera is missing");
      s.images.push_back(name);
    }
    Check(s.images.size() >= 2, dir + ": needs at least two images with cameras");
    scenes.push_back(std::move(s));
  }
  struct Reconstruction {
    colmap::SparseModel model;
    std::vector<SfmPair> pairs;
  };
  std::vector<Reconstruction> reconstructions;
  for (const RatioBenchmarkOptions::SfmScene& scene : options.sfm_scenes) {
    Reconstruction r;
    r.model = colmap::ReadSparseModel(scene.sparse_dir);
    r.pairs = SelectSfmPairs(r.model, options.sfm_pairs, options.sfm_min_shared);
    Check(!r.pairs.empty(), scene.sparse_dir + ": no image pair shares " + std::to_string(options.sfm_min_shared) +
                                " points (SfM data set '" + scene.name + "')");
    reconstructions.push_back(std::move(r));
  }
  size_t total = oxford.size() * 5 + options.synthetic_images.size() * options.synthetic_warps, done = 0;
  for (const Scene& s : scenes) total += s.images.size() - 1;
  for (const Reconstruction& r : reconstructions) total += r.pairs.size();
  auto step = [&] {
    if (progress) progress(++done, total);
  };

  std::map<std::string, RatioDataSet> out;
  for (const std::string& seq : oxford) {
    const FeatureSet a = describe(LoadGrayImage((fs::path(seq) / "img1.png").string()));
    for (int n = 2; n <= 6; ++n) {
      const fs::path img = fs::path(seq) / ("img" + std::to_string(n) + ".png");
      const fs::path hp = fs::path(seq) / ("H1to" + std::to_string(n) + "p.xml");
      Check(fs::exists(img) && fs::exists(hp), seq + ": missing img" + std::to_string(n) + " or its homography");
      const FeatureSet b = describe(LoadGrayImage(img.string()));
      Append(&out["oxford"], HomographySamples(a, b, ReadHomography(hp.string()), options.homography_px));
      step();
    }
  }
  for (const Scene& s : scenes) {
    const fs::path dir = fs::path(options.strecha_scenes[&s - scenes.data()]) / "images";
    FeatureSet a = describe(LoadGrayImage((dir / s.images[0]).string()));
    for (size_t k = 1; k < s.images.size(); ++k) {
      FeatureSet b = describe(LoadGrayImage((dir / s.images[k]).string()));
      const Eigen::Matrix3d F = FundamentalFromCameras(s.cameras.at(s.images[k - 1]), s.cameras.at(s.images[k]));
      auto judge = [&](size_t i, size_t j) {
        const Eigen::Vector2d xa(a.keypoints[i].x, a.keypoints[i].y), xb(b.keypoints[j].x, b.keypoints[j].y);
        return SymmetricEpipolarDistance(F, xa, xb) <= options.epipolar_px ? 1 : 0;
      };
      Append(&out[s.name], CollectRatioSamples(a, b, judge));
      a = std::move(b);
      step();
    }
  }
  for (size_t k = 0; k < reconstructions.size(); ++k) {
    const RatioBenchmarkOptions::SfmScene& scene = options.sfm_scenes[k];
    const Reconstruction& r = reconstructions[k];
    std::map<uint32_t, FeatureSet> described;  // each image once, whatever pairs it is in
    auto features = [&](uint32_t id) -> const FeatureSet& {
      auto it = described.find(id);
      if (it != described.end()) return it->second;
      const colmap::Image& image = r.model.images.at(id);
      const colmap::Camera& camera = r.model.cameras.at(image.camera_id);
      const std::string path = (fs::path(scene.images_dir) / image.name).string();
      const cv::Mat gray = LoadGrayImage(path);
      Check(gray.cols == camera.width && gray.rows == camera.height,
            path + ": " + std::to_string(gray.cols) + "x" + std::to_string(gray.rows) +
                " pixels, but the reconstruction's camera is " + std::to_string(camera.width) + "x" +
                std::to_string(camera.height));
      return described.emplace(id, describe(gray)).first->second;
    };
    for (const SfmPair& pair : r.pairs) {
      const SfmEpipolarJudge truth(r.model, pair.image_a, pair.image_b);
      const FeatureSet& a = features(pair.image_a);
      const FeatureSet& b = features(pair.image_b);
      auto judge = [&](size_t i, size_t j) {
        const double d = truth.Distance({a.keypoints[i].x, a.keypoints[i].y}, {b.keypoints[j].x, b.keypoints[j].y});
        if (std::isnan(d)) return -1;
        return d <= options.epipolar_px ? 1 : 0;
      };
      Append(&out["sfm " + scene.name], CollectRatioSamples(a, b, judge));
      step();
    }
  }
  // Seeds per image and warp: the same pairs whatever the order of the images.
  for (size_t i = 0; i < options.synthetic_images.size(); ++i) {
    const cv::Mat gray = LimitImageSide(LoadGrayImage(options.synthetic_images[i], 32), options.synthetic_max_side);
    const FeatureSet a = describe(gray);
    for (int w = 0; w < options.synthetic_warps; ++w) {
      const uint64_t seed = options.synthetic_seed * 1000003ULL + i * 101ULL + static_cast<uint64_t>(w);
      const SyntheticPair pair = MakeSyntheticPair(gray, options.synthetic_warp, seed);
      Append(&out["synthetic"], HomographySamples(a, describe(pair.b), pair.H, options.homography_px));
      step();
    }
  }
  return out;
}

}  // namespace geodesc
