#include "evaluation/hpatches_regions.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <tuple>

#include "util/error.h"

namespace geodesc {

const char* RegionDetectorName(RegionDetector d) {
  switch (d) {
    case RegionDetector::kDoG: return "dog";
    case RegionDetector::kHessian: return "hessian";
    case RegionDetector::kHarris: return "harris";
  }
  return "?";
}

namespace {

std::vector<double> Sigmas() {
  std::vector<double> s;
  for (int i = 0; i <= 6; ++i) s.push_back(2.0 * std::pow(2.0, i / 2.0));
  return s;
}

// Scale-normalised response of one detector at one sigma (CV_32F).
cv::Mat Response(const cv::Mat& image, RegionDetector detector, double sigma) {
  cv::Mat L, a, b, c;
  if (detector == RegionDetector::kHessian) {
    cv::GaussianBlur(image, L, cv::Size(), sigma);
    cv::Sobel(L, a, CV_32F, 2, 0, 3, 0.25);
    cv::Sobel(L, b, CV_32F, 0, 2, 3, 0.25);
    cv::Sobel(L, c, CV_32F, 1, 1, 3, 0.25);
    cv::Mat det = a.mul(b) - c.mul(c);
    return det * static_cast<float>(std::pow(sigma, 4));
  }
  const double sd = 0.7 * sigma;
  cv::GaussianBlur(image, L, cv::Size(), sd);
  cv::Mat lx, ly;
  cv::Sobel(L, lx, CV_32F, 1, 0, 3, 0.125);
  cv::Sobel(L, ly, CV_32F, 0, 1, 3, 0.125);
  cv::GaussianBlur(lx.mul(lx), a, cv::Size(), sigma);
  cv::GaussianBlur(ly.mul(ly), b, cv::Size(), sigma);
  cv::GaussianBlur(lx.mul(ly), c, cv::Size(), sigma);
  cv::Mat det = a.mul(b) - c.mul(c), tr = a + b;
  return (det - 0.04f * tr.mul(tr)) * static_cast<float>(std::pow(sd, 4));
}

std::vector<DetectedRegion> ScaleSpaceMaxima(const cv::Mat& gray, RegionDetector detector) {
  cv::Mat image;
  gray.convertTo(image, CV_32F, 1.0 / 255.0);
  const std::vector<double> sigmas = Sigmas();
  std::vector<cv::Mat> r, dil;
  for (double s : sigmas) {
    r.push_back(Response(image, detector, s));
    cv::Mat d;
    cv::dilate(r.back(), d, cv::Mat());
    dil.push_back(d);
  }
  std::vector<DetectedRegion> out;
  for (size_t i = 1; i + 1 < sigmas.size(); ++i) {
    for (int y = 1; y + 1 < image.rows; ++y) {
      const float* v = r[i].ptr<float>(y);
      const float* m = dil[i].ptr<float>(y);
      const float* lo = dil[i - 1].ptr<float>(y);
      const float* hi = dil[i + 1].ptr<float>(y);
      for (int x = 1; x + 1 < image.cols; ++x)
        if (v[x] > 0 && v[x] >= m[x] && v[x] > lo[x] && v[x] > hi[x])
          out.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(sigmas[i]), v[x], detector});
    }
  }
  return out;
}

}  // namespace

std::vector<DetectedRegion> DetectRegions(const cv::Mat& gray, RegionDetector detector, size_t max_count) {
  Check(!gray.empty() && gray.type() == CV_8UC1, "region detection needs an 8-bit grayscale image");
  std::vector<DetectedRegion> out;
  if (detector == RegionDetector::kDoG) {
    std::vector<cv::KeyPoint> kps;
    cv::SIFT::create()->detect(gray, kps);
    // One region per (x, y, size): SIFT repeats a point per orientation.
    std::set<std::tuple<float, float, float>> seen;
    for (const cv::KeyPoint& k : kps)
      if (seen.insert({k.pt.x, k.pt.y, k.size}).second)
        out.push_back({k.pt.x, k.pt.y, k.size / 2.0f, k.response, detector});
  } else {
    out = ScaleSpaceMaxima(gray, detector);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const DetectedRegion& a, const DetectedRegion& b) { return a.response > b.response; });
  if (out.size() > max_count) out.resize(max_count);
  return out;
}

}  // namespace geodesc
