// geodesc bench speed IMAGE: per-stage times of the GeoDesc extraction for
// ~10k keypoints, with OpenCV SIFT run in the same process as the baseline.
// Medians of interleaved repeats (this machine's second core is noisy).
#include <algorithm>
#include <iostream>
#include <opencv2/features2d.hpp>
#include <random>

#include "commands.h"
#include "describe/feature_extractor.h"
#include "describe/sift_descriptor.h"
#include "image/image_io.h"
#include "matching/matcher.h"
#include "network/descriptor_network.h"
#include "util/timer.h"

namespace geodesc::cli {

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

void RegisterBench(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Speed benchmarks (print ratios against baselines)");
  bench->require_subcommand(1);
  struct Args {
    std::string image, model;
    int keypoints = 10000, repeat = 3, batch_size = 512;
  };
  auto args = std::make_shared<Args>();
  CLI::App* speed = bench->add_subcommand("speed", "Per-stage extraction and matching times on one image");
  speed->add_option("IMAGE", args->image, "image")->required();
  speed->add_option("--model", args->model, "model file (default: shipped, else random weights)");
  speed->add_option("--keypoints", args->keypoints, "keypoint budget")->capture_default_str();
  speed->add_option("--repeat", args->repeat, "repeats (median reported)")->capture_default_str();
  speed->add_option("--batch-size", args->batch_size, "network batch size")->capture_default_str();
  speed->callback([args] {
    cv::Mat gray = LoadGrayImage(args->image);
    std::string path = args->model.empty() ? DefaultModelPath() : args->model;
    ModelFile model = path.empty() ? RandomL2NetModel(0, kPaperWindowK) : LoadModel(path);
    NetworkOptions net_options;
    net_options.batch_size = args->batch_size;
    DescriptorNetwork network(model, net_options);
    SiftDetectorOptions detector;
    detector.max_keypoints = args->keypoints;
    std::vector<double> t_detect, t_pyramid, t_crop, t_infer, t_match, t_sift_total, t_sift_desc;
    size_t n = 0;
    for (int r = 0; r < std::max(1, args->repeat); ++r) {
      Timer timer;
      Keypoints kps = DetectSiftKeypoints(gray, detector);
      t_detect.push_back(timer.Seconds());
      n = kps.size();
      double pyramid = 0, crop = 0;
      std::vector<float> patches = CropStandardizedPatches(gray, kps, model.window_k, &pyramid, &crop);
      t_pyramid.push_back(pyramid);
      t_crop.push_back(crop);
      cv::Mat desc(static_cast<int>(n), 128, CV_32F);
      timer.Restart();
      network.Describe(patches.data(), n, desc.ptr<float>());
      t_infer.push_back(timer.Seconds());
      // Matching n x n: the image against a noisy copy of itself.
      cv::Mat noise(desc.size(), CV_32F);
      cv::randn(noise, 0, 0.05);
      cv::Mat other = desc + noise;
      for (int i = 0; i < other.rows; ++i) other.row(i) /= cv::norm(other.row(i));
      timer.Restart();
      std::vector<Match> m = MatchDescriptors(desc, other, MatchOptions{});
      t_match.push_back(timer.Seconds());
      // Baseline: OpenCV SIFT detect + describe, and describe alone on our keypoints.
      timer.Restart();
      std::vector<cv::KeyPoint> cv_kps;
      cv::Mat cv_desc;
      cv::SIFT::create(args->keypoints)->detectAndCompute(gray, cv::noArray(), cv_kps, cv_desc);
      t_sift_total.push_back(timer.Seconds());
      timer.Restart();
      ComputeSiftDescriptors(gray, kps, false);
      t_sift_desc.push_back(timer.Seconds());
    }
    double detect = Median(t_detect), pyramid = Median(t_pyramid), crop = Median(t_crop);
    double infer = Median(t_infer), match = Median(t_match);
    double total = detect + pyramid + crop + infer;
    double sift_total = Median(t_sift_total), sift_desc = Median(t_sift_desc);
    const double gflop = 2.0 * 39.0e6 * n / 1e9;  // ~39 M multiply-adds per patch
    std::printf("image %dx%d, %zu keypoints, model window k = %.2f, %d repeats (medians), device %s\n",
                gray.cols, gray.rows, n, model.window_k, args->repeat, network.device_name().c_str());
    std::printf("  detection (SIFT DoG)     %8.1f ms\n", detect * 1e3);
    std::printf("  scale-space pyramid      %8.1f ms\n", pyramid * 1e3);
    std::printf("  cropping + standardise   %8.1f ms   (%zu patches)\n", crop * 1e3, n);
    std::printf("  inference                %8.1f ms   %.0f patches/s, %.0f GFLOP/s\n", infer * 1e3,
                n / infer, gflop / infer);
    std::printf("  matching %zux%zu mutual+ratio %6.1f ms\n", n, n, match * 1e3);
    std::printf("  GeoDesc extraction total %8.1f ms\n", total * 1e3);
    std::printf("baseline OpenCV SIFT detectAndCompute %8.1f ms -> GeoDesc / SIFT = %.2fx\n", sift_total * 1e3,
                total / sift_total);
    std::printf("baseline OpenCV SIFT descriptors on the same keypoints %6.1f ms -> inference / SIFT-describe = %.2fx\n",
                sift_desc * 1e3, infer / sift_desc);
  });
}

}  // namespace geodesc::cli
