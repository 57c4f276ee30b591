#include "colmap/model_view.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace geodesc::colmap {

cv::Mat DrawModelView(const SparseModel& model, int size, const std::string& title) {
  cv::Mat canvas(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<Eigen::Vector3d> cameras;
  for (const auto& [id, image] : model.images) cameras.push_back(CameraCenter(image));
  if (model.points3D.size() >= 3) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& [id, p] : model.points3D) mean += p.xyz;
    mean /= static_cast<double>(model.points3D.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& [id, p] : model.points3D) cov += (p.xyz - mean) * (p.xyz - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // eigenvalues ascending
    const Eigen::Vector3d u = eig.eigenvectors().col(2), v = eig.eigenvectors().col(1);
    // Bounds from the 1st / 99th percentiles of the points, widened to hold the cameras:
    // a few stray points must not shrink the scene to a dot.
    std::vector<double> us, vs;
    for (const auto& [id, p] : model.points3D) {
      us.push_back((p.xyz - mean).dot(u));
      vs.push_back((p.xyz - mean).dot(v));
    }
    auto quantile = [](std::vector<double> x, double q) {
      const size_t k = static_cast<size_t>(q * static_cast<double>(x.size() - 1));
      std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(k), x.end());
      return x[k];
    };
    double u0 = quantile(us, 0.01), u1 = quantile(us, 0.99), v0 = quantile(vs, 0.01), v1 = quantile(vs, 0.99);
    for (const Eigen::Vector3d& c : cameras) {
      u0 = std::min(u0, (c - mean).dot(u)); u1 = std::max(u1, (c - mean).dot(u));
      v0 = std::min(v0, (c - mean).dot(v)); v1 = std::max(v1, (c - mean).dot(v));
    }
    const double margin = 0.06 * size, span = std::max({u1 - u0, v1 - v0, 1e-9});
    const double scale = (size - 2 * margin) / span;
    auto pixel = [&](const Eigen::Vector3d& x) {
      const double pu = (x - mean).dot(u), pv = (x - mean).dot(v);
      return cv::Point(static_cast<int>(margin + (pu - (u0 + u1) / 2) * scale + (size - 2 * margin) / 2),
                       static_cast<int>(margin - (pv - (v0 + v1) / 2) * scale + (size - 2 * margin) / 2));
    };
    for (const auto& [id, p] : model.points3D) {
      const cv::Point q = pixel(p.xyz);
      if (q.x >= 0 && q.y >= 0 && q.x < size && q.y < size)
        canvas.at<cv::Vec3b>(q) = cv::Vec3b(p.rgb[2], p.rgb[1], p.rgb[0]);
    }
    for (const Eigen::Vector3d& c : cameras) cv::circle(canvas, pixel(c), 5, cv::Scalar(0, 0, 220), cv::FILLED);
  }
  const std::string caption = title + " (" + std::to_string(model.images.size()) + " cameras, " +
                              std::to_string(model.points3D.size()) + " points)";
  cv::putText(canvas, caption, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return canvas;
}

}  // namespace geodesc::colmap
