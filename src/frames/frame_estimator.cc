#include "frames/frame_estimator.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "features/patch_sampler.h"
#include "image/scale_space.h"
#include "network/frame_network.h"
#include "util/error.h"
#include "util/shipped_files.h"
#include "util/timer.h"

namespace geodesc {

namespace fs = std::filesystem;

void FrameOptions::Check() const {
  geodesc::Check(std::isfinite(region) && region > 0 && region <= 64, "frame region must be in (0, 64] sigmas");
  if (method == FrameMethod::kBaumberg) baumberg.Check();
}

std::string DefaultFrameWeightsPath(const std::string& file) {
  if (const char* env = std::getenv("GEODESC_FRAME_WEIGHTS")) return (fs::path(env) / file).string();
#ifdef GEODESC_SOURCE_DIR
  return (fs::path(GEODESC_SOURCE_DIR).parent_path() / "shared/models" / file).string();
#else
  return (fs::path("../shared/models") / file).string();
#endif
}

std::string DefaultOwnFrameWeightsPath(const std::string& file) {
  if (const char* env = std::getenv("GEODESC_OWN_FRAME_WEIGHTS")) return (fs::path(env) / file).string();
  const std::string relative = "models/frames/" + file;
  const std::string found = FindShippedFile(relative);
  if (!found.empty()) return found;
  // None there: the last place looked, for the error message.
  const std::vector<std::string> candidates = ShippedFileCandidates(relative);
  return candidates.empty() ? relative : candidates.back();
}

std::string FrameWeightsPath(const FrameOptions& options, FrameNetworkKind kind) {
  const bool affnet = kind == FrameNetworkKind::kAffNet;
  const std::string& given = affnet ? options.affnet_path : options.orinet_path;
  if (!given.empty()) return given;
  const std::string file = affnet ? "affnet.pth" : "orinet.pth";
  return UsesOwnFrameWeights(options.method) ? DefaultOwnFrameWeightsPath(file) : DefaultFrameWeightsPath(file);
}

std::string FrameWeightsHint(const FrameOptions& options) {
  return UsesOwnFrameWeights(options.method)
             ? "the project's own, models/frames/; set GEODESC_OWN_FRAME_WEIGHTS to another folder"
             : "the published ones, from ../shared/models; set GEODESC_FRAME_WEIGHTS to its folder";
}

PatchSamplerOptions FrameNetworkSampler(double region) {
  PatchSamplerOptions o;
  o.window_k = 2 * region;
  o.level_blur = 0.75 * o.window_k / o.patch_size;
  o.standardize = false;  // the networks standardise
  return o;
}

namespace {

std::unique_ptr<FrameNetwork> Load(FrameNetworkKind kind, const FrameOptions& options, const NetworkOptions& network) {
  const std::string path = FrameWeightsPath(options, kind);
  std::error_code ec;
  Check(fs::is_regular_file(path, ec), std::string(FrameNetworkName(kind)) + " weights not found at " + path + " (" +
                                           FrameWeightsHint(options) + ")");
  return std::make_unique<FrameNetwork>(LoadFrameNetwork(kind, path, network));
}

// The keypoint whose frame is scale * `frame` at kp's position.
Keypoint WithFrame(const Keypoint& kp, const PatchFrame& frame) {
  Keypoint out = kp;
  SetKeypointFrame({kp.scale * frame.a, kp.scale * frame.b, kp.scale * frame.c, kp.scale * frame.d}, &out);
  return out;
}

}  // namespace

FrameEstimator::FrameEstimator(const FrameOptions& options, const NetworkOptions& network) : options_(options) {
  options.Check();
  geodesc::Check(options.method != FrameMethod::kDefault,
                 "frames 'default' names no frame method: resolve it for the descriptor first (ResolvedFrameMethod)");
  if (UsesAffNet(options.method)) affnet_ = Load(FrameNetworkKind::kAffNet, options, network);
  if (UsesOriNet(options.method)) orinet_ = Load(FrameNetworkKind::kOriNet, options, network);
}

FrameEstimator::~FrameEstimator() = default;
FrameEstimator::FrameEstimator(FrameEstimator&&) noexcept = default;
FrameEstimator& FrameEstimator::operator=(FrameEstimator&&) noexcept = default;

std::string FrameEstimator::backend_name() const {
  std::string s;
  if (affnet_) s = "AffNet " + affnet_->backend_name();
  if (orinet_) s += (s.empty() ? "" : ", ") + ("OriNet " + orinet_->backend_name());
  return s;
}

void FrameEstimator::Estimate(const cv::Mat& gray, Keypoints* keypoints, FrameTimings* timings) const {
  FrameTimings t;
  if (timings) *timings = t;
  if (keypoints->empty()) return;
  if (options_.method == FrameMethod::kBaumberg) {
    Timer timer;
    EstimateAffineShapes(gray, options_.baumberg, keypoints);
    t.cropping = timer.Seconds();
    if (timings) *timings = t;
    return;
  }
  if (!affnet_ && !orinet_) return;
  Keypoints& kps = *keypoints;
  const size_t n = kps.size();
  const PatchSamplerOptions sampler = FrameNetworkSampler(options_.region);
  Timer timer;
  const ScaleSpace scale_space(gray, SampledBlur(MinScale(kps), sampler), SampledBlur(MaxScale(kps), sampler));
  t.pyramid = timer.Seconds();
  // Each keypoint's frame so far, without its scale: the upright circle first.
  std::vector<PatchFrame> frame(n, PatchFrame{});
  Keypoints work(n);
  std::vector<float> patches(n * 1024);
  auto crop = [&] {
    Timer c;
    for (size_t i = 0; i < n; ++i) work[i] = WithFrame(kps[i], frame[i]);
    SamplePatches(scale_space, work, sampler, patches.data());
    t.cropping += c.Seconds();
  };
  // One network on the patches of the frames so far; its frame multiplies each on the right.
  auto apply = [&](const FrameNetwork& net, auto&& frame_of) {
    crop();
    Timer c;
    std::vector<float> out(n * static_cast<size_t>(net.outputs()));
    net.Run(patches.data(), n, out.data());
    t.inference += c.Seconds();
    for (size_t i = 0; i < n; ++i) frame[i] = Multiply(frame[i], frame_of(&out[i * net.outputs()]));
  };
  if (affnet_) apply(*affnet_, [](const float* x) { return AffNetShape(x); });
  if (orinet_) apply(*orinet_, [](const float* y) { return OriNetRotation(OriNetAngle(y)); });
  for (size_t i = 0; i < n; ++i) {
    const float orientation = kps[i].orientation;
    kps[i] = WithFrame(kps[i], frame[i]);
    // affnet alone: the shape, turned to point along the detector's orientation.
    if (!orinet_) kps[i].orientation = orientation;
  }
  if (timings) *timings = t;
}

}  // namespace geodesc
