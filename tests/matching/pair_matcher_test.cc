#include "matching/pair_matcher.h"

#include <gtest/gtest.h>

#include <limits>

#include "util/error.h"

namespace geodesc {
namespace {

FeatureSet Features(const std::string& model_id, DescriptionSettings description) {
  FeatureSet f;
  f.model_id = model_id;
  f.description = description;
  f.descriptors = cv::Mat(2, 128, CV_32F, cv::Scalar(0));
  return f;
}

// Features are compared only with features made the same way: one model, and
// one description of its patches (pooled descriptors are averages over window
// sizes, so a pooled set matched against a plain one loses matches silently).
TEST(CheckComparable, RefusesAnotherModelOrDescription) {
  const DescriptionSettings plain, pooled{5, 0.25f, FrameMethod::kSift}, affine{1, 0, FrameMethod::kAffNet};
  EXPECT_NO_THROW(CheckComparable(Features("m", pooled), Features("m", pooled), "a", "b"));
  try {
    CheckComparable(Features("m", plain), Features("m", pooled), "a.gdf", "b.gdf");
    FAIL() << "pooled against plain was accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "a.gdf and b.gdf were described differently (one window vs 5 windows 2^0.25 apart); extract both "
                 "with the same --domain-pooling and --frames");
  }
  EXPECT_THROW(CheckComparable(Features("m", plain), Features("m", affine), "a", "b"), Error);
  EXPECT_THROW(CheckComparable(Features("m", pooled), Features("m", {5, 0.125f, FrameMethod::kSift}), "a", "b"), Error);
  EXPECT_THROW(CheckComparable(Features("m", plain), Features("n", plain), "a", "b"), Error);
}

// One rule for every command and for Python: nothing given, the descriptor's
// own ratio; off; a threshold in (0, 1); nothing else.
TEST(RatioTestOptions, OwnRatioOffOrAThresholdInsideTheUnitInterval) {
  EXPECT_FLOAT_EQ(RatioTestOptions{}.Resolve(0.886f), 0.886f);
  EXPECT_FLOAT_EQ((RatioTestOptions{std::nullopt, true}).Resolve(0.886f), 0.0f);
  EXPECT_FLOAT_EQ((RatioTestOptions{0.7f, false}).Resolve(0.886f), 0.7f);
  for (float bad : {0.0f, -1.0f, -0.5f, 1.0f, 1.5f, std::numeric_limits<float>::quiet_NaN(),
                    std::numeric_limits<float>::infinity()}) {
    try {
      (RatioTestOptions{bad, false}).Resolve(0.886f);
      FAIL() << "no error for " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--ratio: must be in (0, 1), got ", 0), 0u) << e.what();
    }
  }
  EXPECT_THROW((RatioTestOptions{0.7f, true}).Check(), Error);  // a threshold and off
}

}  // namespace
}  // namespace geodesc
