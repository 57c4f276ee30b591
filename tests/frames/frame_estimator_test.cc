// The frame stage: method names, the published networks' frames on a
// generated image (positions and scales kept, orientations that turn with the
// image, shapes of determinant 1), and one-line errors for missing weights and
// for methods a descriptor cannot take.
#include "frames/frame_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "describe/feature_extractor.h"
#include "features/patch_sampler.h"
#include "features/sift_detector.h"
#include "network/frame_network.h"
#include "support/test_images.h"
#include "util/error.h"

namespace geodesc {
namespace {

bool HaveWeights() {
  return std::filesystem::exists(DefaultFrameWeightsPath("affnet.pth")) &&
         std::filesystem::exists(DefaultFrameWeightsPath("orinet.pth"));
}
#define SKIP_WITHOUT_WEIGHTS()                                                                             \
  if (!HaveWeights())                                                                                      \
  GTEST_SKIP() << DefaultFrameWeightsPath("affnet.pth") << " or orinet.pth is missing (the published AffNet / " \
                                                           "OriNet weights live in ../shared/models)"

TEST(FrameMethod, NamesRoundTripAndUnknownNamesListTheMethods) {
  for (const char* name : {"default", "sift", "upright", "baumberg", "orinet", "affnet", "affnet+orinet", "ours-orinet",
                           "ours-affnet", "ours"})
    EXPECT_STREQ(FrameMethodName(ParseFrameMethod(name)), name);
  try {
    ParseFrameMethod("hessian");
    FAIL() << "an unknown method was accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "unknown frames 'hessian' (expected default, sift, upright, baumberg, orinet, affnet, "
                 "affnet+orinet, ours-orinet, ours-affnet or ours)");
  }
  EXPECT_TRUE(IsAffine(FrameMethod::kAffNetOriNet));
  EXPECT_FALSE(IsAffine(FrameMethod::kOriNet));
  // The project's own networks: the same layouts, other weights.
  EXPECT_TRUE(IsAffine(FrameMethod::kOurs) && UsesOriNet(FrameMethod::kOurs) && UsesOwnFrameWeights(FrameMethod::kOurs));
  EXPECT_TRUE(UsesOriNet(FrameMethod::kOursOriNet) && !UsesAffNet(FrameMethod::kOursOriNet));
  EXPECT_TRUE(UsesAffNet(FrameMethod::kOursAffNet) && !UsesOriNet(FrameMethod::kOursAffNet));
  EXPECT_FALSE(UsesOwnFrameWeights(FrameMethod::kAffNetOriNet));
  FrameOptions o;
  o.method = FrameMethod::kOurs;
  EXPECT_NE(FrameWeightsPath(o, FrameNetworkKind::kAffNet).find("frames/affnet.pth"), std::string::npos);
  o.method = FrameMethod::kAffNet;
  EXPECT_EQ(FrameWeightsPath(o, FrameNetworkKind::kAffNet), DefaultFrameWeightsPath("affnet.pth"));
  o.affnet_path = "given.pth";
  EXPECT_EQ(FrameWeightsPath(o, FrameNetworkKind::kAffNet), "given.pth");
}

TEST(FrameEstimator, MissingWeightsAreAOneLineErrorNamingTheFile) {
  FrameOptions o;
  o.method = FrameMethod::kOriNet;
  o.orinet_path = "/nonexistent/orinet.pth";
  try {
    FrameEstimator e(o, NetworkOptions{});
    FAIL() << "missing weights were accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/orinet.pth"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

TEST(FrameEstimator, SiftDescriptorsRefuseNetworkFrames) {
  ExtractionOptions o;
  o.kind = DescriptorKind::kSift;
  o.frames.method = FrameMethod::kAffNet;
  EXPECT_THROW(o.Check(), Error);
  o.frames.method = FrameMethod::kUpright;
  EXPECT_NO_THROW(o.Check());
}

// The default frames depend on the descriptor: the validation scenes' winner for
// the GeoDesc model, SIFT's own for the SIFT descriptors (which refuse any
// other), and an upright detector keeps its meaning; the default never reaches
// the frame stage unresolved.
TEST(FrameEstimator, DefaultFramesResolvePerDescriptor) {
  ExtractionOptions o;
  EXPECT_EQ(o.frames.method, FrameMethod::kDefault);
  EXPECT_EQ(ResolvedFrameMethod(o), FrameMethod::kOursAffNet);
  for (DescriptorKind kind : {DescriptorKind::kSift, DescriptorKind::kRootSift, DescriptorKind::kDspSift,
                              DescriptorKind::kTfeat}) {
    o.kind = kind;
    EXPECT_EQ(ResolvedFrameMethod(o), FrameMethod::kSift);
    EXPECT_NO_THROW(o.Check());
  }
  o.kind = DescriptorKind::kGeoDesc;
  o.detector.upright = true;
  EXPECT_EQ(ResolvedFrameMethod(o), FrameMethod::kUpright);
  o.detector.upright = false;
  o.frames.method = FrameMethod::kAffNet;
  EXPECT_EQ(ResolvedFrameMethod(o), FrameMethod::kAffNet);
  FrameOptions unresolved;
  unresolved.method = FrameMethod::kDefault;
  EXPECT_THROW(FrameEstimator(unresolved, NetworkOptions{}), Error);
  EXPECT_FALSE(IsValidFrameMethod(static_cast<uint32_t>(FrameMethod::kDefault)));  // never in a feature file
}

// Every method keeps the detector's positions and scales, and no keypoint is dropped.
TEST(FrameEstimator, KeepsPositionsScalesAndEveryKeypoint) {
  SKIP_WITHOUT_WEIGHTS();
  const cv::Mat image = testing::TexturedImage(320, 240, 3);
  SiftDetectorOptions d;
  d.max_keypoints = 300;
  const Keypoints detected = DetectSiftKeypoints(image, d);
  ASSERT_GT(detected.size(), 50u);
  for (FrameMethod m : {FrameMethod::kOriNet, FrameMethod::kAffNet, FrameMethod::kAffNetOriNet}) {
    FrameOptions o;
    o.method = m;
    Keypoints k = detected;
    FrameEstimator(o, NetworkOptions{}).Estimate(image, &k);
    ASSERT_EQ(k.size(), detected.size()) << FrameMethodName(m);
    size_t shaped = 0;
    for (size_t i = 0; i < k.size(); ++i) {
      EXPECT_EQ(k[i].x, detected[i].x);
      EXPECT_EQ(k[i].y, detected[i].y);
      EXPECT_NEAR(k[i].scale, detected[i].scale, 1e-3 * detected[i].scale);
      EXPECT_NEAR(k[i].shape_xx * k[i].shape_yy - k[i].shape_xy * k[i].shape_xy, 1.0, 1e-4);
      if (k[i].HasAffineShape()) ++shaped;
      // AffNet alone keeps the detector's orientation.
      if (m == FrameMethod::kAffNet) EXPECT_EQ(k[i].orientation, detected[i].orientation);
    }
    if (IsAffine(m)) EXPECT_GT(shaped, k.size() / 2) << FrameMethodName(m);
    else EXPECT_EQ(shaped, 0u);
  }
}

// The image turned a quarter (exactly, by transposing and flipping): OriNet's
// orientation at each keypoint turns with it. The detector's positions map
// exactly, so the keypoints are the same ones described in the turned image.
TEST(FrameEstimator, OriNetOrientationsTurnWithTheImage) {
  SKIP_WITHOUT_WEIGHTS();
  const cv::Mat image = testing::TexturedImage(320, 240, 5);
  cv::Mat turned;
  cv::rotate(image, turned, cv::ROTATE_90_CLOCKWISE);  // (x, y) -> (h - 1 - y, x)
  SiftDetectorOptions d;
  d.max_keypoints = 200;
  d.upright = true;
  Keypoints a = DetectSiftKeypoints(image, d), b;
  for (const Keypoint& kp : a) {
    Keypoint t = kp;
    t.x = static_cast<float>(image.rows - 1) - kp.y;
    t.y = kp.x;
    b.push_back(t);
  }
  FrameOptions o;
  o.method = FrameMethod::kOriNet;
  const FrameEstimator estimator(o, NetworkOptions{});
  estimator.Estimate(image, &a);
  estimator.Estimate(turned, &b);
  std::vector<double> error;
  for (size_t i = 0; i < a.size(); ++i) {
    const double turn = b[i].orientation - a[i].orientation - M_PI / 2;
    error.push_back(std::abs(std::remainder(turn, 2 * M_PI)) * 180 / M_PI);
  }
  std::nth_element(error.begin(), error.begin() + error.size() / 2, error.end());
  EXPECT_LT(error[error.size() / 2], 5.0) << "median orientation error, degrees";
}

}  // namespace
}  // namespace geodesc
