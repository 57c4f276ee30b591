#include "describe/pipelined_extraction.h"

#include <gtest/gtest.h>

#include "network/model_file.h"
#include "support/error_of.h"
#include "support/scoped_temp_dir.h"
#include "support/test_images.h"

namespace geodesc {
namespace {

class PipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteModelFile(dir_ / "random.gdm", RandomL2NetModel(4, kPaperWindowK), false);
    options_.model_path = dir_ / "random.gdm";
    options_.detector.max_keypoints = 150;
    options_.network.batch_size = 64;  // several batches per image
    for (int i = 0; i < 4; ++i) images_.push_back(testing::TexturedImage(200 + 24 * i, 160, 30 + i));
  }
  testing::ScopedTempDir dir_;
  ExtractionOptions options_;
  std::vector<cv::Mat> images_;
};

TEST_F(PipelineTest, SameFeaturesAsOneAfterAnother) {
  FeatureExtractor extractor(options_);
  std::vector<FeatureSet> sequential;
  for (const cv::Mat& img : images_) sequential.push_back(extractor.Extract(img));
  std::vector<size_t> order;
  PipelineTimings t = ExtractPipelined(
      extractor, images_.size(), [&](size_t i) { return images_[i]; },
      [&](size_t i, FeatureSet&& f) {
        order.push_back(i);
        const FeatureSet& want = sequential[i];
        ASSERT_EQ(f.size(), want.size());
        ASSERT_GT(f.size(), 20u);
        for (size_t k = 0; k < f.size(); ++k) {
          EXPECT_EQ(f.keypoints[k].x, want.keypoints[k].x);
          EXPECT_EQ(f.keypoints[k].scale, want.keypoints[k].scale);
        }
        EXPECT_EQ(cv::norm(f.descriptors, want.descriptors, cv::NORM_INF), 0.0);  // bit-identical
        EXPECT_EQ(f.image_width, want.image_width);
        EXPECT_EQ(f.model_id, want.model_id);
      });
  EXPECT_EQ(order, (std::vector<size_t>{0, 1, 2, 3}));
  EXPECT_GT(t.stages.inference, 0.0);
  EXPECT_GT(t.wall, 0.0);
}

TEST_F(PipelineTest, ErrorsReachTheCaller) {
  FeatureExtractor extractor(options_);
  size_t sunk = 0;
  auto load = [&](size_t i) -> cv::Mat {
    if (i == 2) throw Error("cannot read image 2");
    return images_[i];
  };
  EXPECT_EQ(testing::ErrorOf([&] { ExtractPipelined(extractor, 4, load, [&](size_t, FeatureSet&&) { ++sunk; }); }),
            "cannot read image 2");
  EXPECT_EQ(sunk, 2u);  // images 0 and 1 were delivered, nothing after the failure
  // A colour image is refused by the worker's Prepare(), with the extractor's message.
  cv::Mat colour(50, 50, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_NE(testing::ErrorOf([&] {
              ExtractPipelined(extractor, 1, [&](size_t) { return colour; }, [](size_t, FeatureSet&&) {});
            }).find("8-bit grayscale"),
            std::string::npos);
  // Nothing to do: the callbacks are never called.
  ExtractPipelined(extractor, 0, [&](size_t) -> cv::Mat { throw Error("no"); }, [&](size_t, FeatureSet&&) { ++sunk; });
  EXPECT_EQ(sunk, 2u);
}

}  // namespace
}  // namespace geodesc
