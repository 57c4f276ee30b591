#include "support/test_images.h"

#include <unistd.h>

#include <filesystem>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace geodesc::testing {

cv::Mat TexturedImage(int width, int height, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat acc(height, width, CV_32F, cv::Scalar(0));
  for (int scale = 4; scale <= 64; scale *= 2) {
    cv::Mat small(std::max(2, height / scale), std::max(2, width / scale), CV_32F);
    rng.fill(small, cv::RNG::UNIFORM, -1.0, 1.0);
    cv::Mat up;
    cv::resize(small, up, acc.size(), 0, 0, cv::INTER_CUBIC);
    acc += up * (0.3 + 0.02 * scale);
  }
  cv::Mat img;
  cv::normalize(acc, img, 40, 215, cv::NORM_MINMAX);
  img.convertTo(img, CV_8U);
  const int shapes = width * height / 2000;
  for (int i = 0; i < shapes; ++i) {
    cv::Point c(rng.uniform(0, width), rng.uniform(0, height));
    int value = rng.uniform(0, 256);
    if (rng.uniform(0, 2) == 0) {
      cv::circle(img, c, rng.uniform(2, 14), cv::Scalar(value), cv::FILLED, cv::LINE_AA);
    } else {
      cv::Point d(c.x + rng.uniform(-20, 20), c.y + rng.uniform(-20, 20));
      cv::line(img, c, d, cv::Scalar(value), rng.uniform(1, 5), cv::LINE_AA);
    }
  }
  cv::GaussianBlur(img, img, cv::Size(), 0.7);
  return img;
}

void WriteHomographySequence(const std::string& dir, int width, int height, uint64_t seed, double degrees_step,
                             double scale_step) {
  std::filesystem::create_directories(dir);
  const cv::Mat ref = TexturedImage(width, height, seed);
  cv::imwrite(dir + "/img1.png", ref);
  for (int k = 1; k <= 5; ++k) {
    const cv::Mat A = cv::getRotationMatrix2D(cv::Point2f(width / 2.0f, height / 2.0f), degrees_step * k,
                                              1.0 - scale_step * k);
    cv::Mat H = cv::Mat::eye(3, 3, CV_64F), out;
    A.copyTo(H.rowRange(0, 2));
    cv::warpPerspective(ref, out, H, ref.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    const std::string n = std::to_string(k + 1);
    cv::imwrite(dir + "/img" + n + ".png", out);
    cv::FileStorage fs(dir + "/H1to" + n + "p.xml", cv::FileStorage::WRITE);
    fs << "H1" + n << H;
  }
}

std::vector<uint8_t> JpegClaimingSize(const cv::Mat& image, int width, int height) {
  std::vector<uint8_t> jpeg;
  cv::imencode(".jpg", image, jpeg);
  for (size_t i = 2; i + 9 < jpeg.size(); ++i) {
    if (jpeg[i] != 0xFF || jpeg[i + 1] != 0xC0) continue;
    // FF C0, length (2), precision (1), height (2), width (2): big-endian.
    jpeg[i + 5] = static_cast<uint8_t>(height >> 8);
    jpeg[i + 6] = static_cast<uint8_t>(height);
    jpeg[i + 7] = static_cast<uint8_t>(width >> 8);
    jpeg[i + 8] = static_cast<uint8_t>(width);
    return jpeg;
  }
  return {};
}

std::string MakeTempDir(const std::string& prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "XXXXXX")).string();
  char* dir = ::mkdtemp(pattern.data());
  return dir ? std::string(dir) : std::string();
}

}  // namespace geodesc::testing
