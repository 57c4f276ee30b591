#include "colmap/model_view.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "colmap/camera.h"
#include "util/error.h"

namespace geodesc::colmap {

namespace {

const cv::Scalar kCameraColour(40, 40, 210);  // BGR: red
constexpr double kCameraTint = 0.25;         // opacity of a pyramid's fill

double TextScale(int size) { return std::max(0.4, size / 1500.0); }
int LineHeight(int size) { return static_cast<int>(std::lround(40 * TextScale(size))); }
// The caption's three lines and a gap; the scene is drawn below.
int CaptionHeight(int size) { return 3 * LineHeight(size) + LineHeight(size) / 2; }

// Rows of the world-to-camera rotation: the camera's axes in model coordinates.
Eigen::Vector3d CameraAxis(const Image& image, int axis) {
  return QvecToRotation(image.qvec).row(axis).transpose();
}

// COLMAP's image y axis points down: the camera's up is -y.
Eigen::Vector3d MeanCameraUp(const SparseModel& model) {
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (const auto& [id, image] : model.images) up -= CameraAxis(image, 1);
  // Without cameras, COLMAP's convention: the first camera's frame, y down.
  return up.norm() > 1e-9 ? Eigen::Vector3d(up.normalized()) : Eigen::Vector3d(-Eigen::Vector3d::UnitY());
}

// `v` or -v, whichever has its largest component positive (a deterministic sign).
Eigen::Vector3d CanonicalSign(const Eigen::Vector3d& v) {
  Eigen::Index k = 0;
  v.cwiseAbs().maxCoeff(&k);
  return v(k) < 0 ? Eigen::Vector3d(-v) : v;
}

double Quantile(std::vector<double> x, double q) {
  const size_t k = static_cast<size_t>(q * static_cast<double>(x.size() - 1));
  std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(k), x.end());
  return x[k];
}

// The image corners as rays (z = 1) in camera coordinates; a 4:3 camera of
// about 60 degrees where the model has no usable calibration.
std::vector<Eigen::Vector3d> CornerRays(const SparseModel& model, const Image& image) {
  std::vector<Eigen::Vector3d> rays = {{-0.5, -0.375, 1}, {0.5, -0.375, 1}, {0.5, 0.375, 1}, {-0.5, 0.375, 1}};
  const auto it = model.cameras.find(image.camera_id);
  if (it == model.cameras.end() || it->second.width <= 0 || it->second.height <= 0) return rays;
  try {
    const Eigen::Matrix3d K = CalibrationMatrix(it->second);
    const double w = it->second.width, h = it->second.height;
    const double corners[4][2] = {{0, 0}, {w, 0}, {w, h}, {0, h}};  // top-left first, clockwise on the image
    for (int k = 0; k < 4; ++k)
      rays[k] = {(corners[k][0] - K(0, 2)) / K(0, 0), (corners[k][1] - K(1, 2)) / K(1, 1), 1};
  } catch (const Error&) {
    return rays;
  }
  // Very wide lenses: a base no wider than the pyramid is deep.
  double widest = 1;
  for (const Eigen::Vector3d& r : rays) widest = std::max({widest, std::abs(r.x()), std::abs(r.y())});
  for (Eigen::Vector3d& r : rays) r = Eigen::Vector3d(r.x() / widest, r.y() / widest, 1);
  return rays;
}

// `text` at `at`, its scale reduced as far as needed to fit in `width` pixels.
void PutLine(const std::string& text, cv::Point at, int width, double scale, const cv::Scalar& colour, cv::Mat* canvas) {
  int baseline = 0;
  const int w = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width;
  if (w > width) scale *= static_cast<double>(width) / w;
  cv::putText(*canvas, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

cv::Point Round(const cv::Point2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
}

// Pale colours darkened to at most this luminance, so that a white wall or
// the sky still shows on the white background; dark ones stay as they are.
cv::Vec3b VisibleOnWhite(const std::array<uint8_t, 3>& rgb) {
  constexpr double kMaxLuminance = 165;
  const double luminance = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2];
  const double f = luminance > kMaxLuminance ? kMaxLuminance / luminance : 1.0;
  return cv::Vec3b(static_cast<uchar>(rgb[2] * f), static_cast<uchar>(rgb[1] * f), static_cast<uchar>(rgb[0] * f));
}

void DrawCamera(const SparseModel& model, const Image& image, const ModelView& view, int size, cv::Mat* canvas) {
  const Eigen::Vector3d c = CameraCenter(image);
  const Eigen::Matrix3d to_world = QvecToRotation(image.qvec).transpose();
  const cv::Point apex = Round(view.Pixel(c));
  std::vector<cv::Point> base, all = {apex};
  for (const Eigen::Vector3d& ray : CornerRays(model, image)) {
    base.push_back(Round(view.Pixel(c + view.frustum_depth * (to_world * ray))));
    all.push_back(base.back());
  }
  // A light fill of the pyramid's outline, then its edges: the open end
  // points where the camera looks, whichever way it lies in the picture.
  std::vector<cv::Point> hull;
  cv::convexHull(all, hull);
  const cv::Rect box = cv::boundingRect(hull) & cv::Rect(0, 0, canvas->cols, canvas->rows);
  if (!box.empty()) {
    cv::Mat roi = (*canvas)(box), fill = roi.clone();
    for (cv::Point& p : hull) p -= box.tl();
    cv::fillConvexPoly(fill, hull, kCameraColour, cv::LINE_AA);
    cv::addWeighted(fill, kCameraTint, roi, 1 - kCameraTint, 0, roi);
  }
  const int thickness = std::max(1, static_cast<int>(std::lround(size / 900.0)));
  for (const cv::Point& corner : base) cv::line(*canvas, apex, corner, kCameraColour, thickness, cv::LINE_AA);
  cv::polylines(*canvas, base, true, kCameraColour, thickness, cv::LINE_AA);
  // The image's top edge thicker: which way is up for the camera.
  cv::line(*canvas, base[0], base[1], kCameraColour, thickness + 1, cv::LINE_AA);
  cv::circle(*canvas, apex, thickness + 1, kCameraColour, cv::FILLED, cv::LINE_AA);
}

// The model's axes, projected, in the caption band's right corner.
void DrawAxes(const ModelView& view, int size, cv::Mat* canvas) {
  const double box = CaptionHeight(size), length = 0.3 * box;
  const cv::Point2d o(size - box / 2, box / 2);
  const char* names[3] = {"X", "Y", "Z"};
  const cv::Scalar colours[3] = {cv::Scalar(40, 40, 200), cv::Scalar(30, 150, 30), cv::Scalar(200, 80, 30)};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
    const cv::Point2d d(e.dot(view.right) * length, -e.dot(view.up) * length);
    cv::arrowedLine(*canvas, Round(o), Round(o + d), colours[k], 1, cv::LINE_AA, 0, 0.25);
    // An axis seen end-on: its label says whether it points at the viewer.
    const bool end_on = std::hypot(d.x, d.y) < 0.3 * length;
    const std::string label = std::string(names[k]) + (end_on ? (e.dot(view.Toward()) > 0 ? " (out)" : " (in)") : "");
    const double scale = 0.8 * TextScale(size);
    int baseline = 0;
    const cv::Size text = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
    cv::Point2d at = o + d * 1.2 + cv::Point2d(-text.width / 2.0, text.height / 2.0);
    if (end_on) at = o + cv::Point2d(-text.width / 2.0, length + text.height + 2);  // below the triad
    at.x = std::clamp(at.x, 2.0, size - 2.0 - text.width);
    cv::putText(*canvas, label, Round(at), cv::FONT_HERSHEY_SIMPLEX, scale, colours[k], 1, cv::LINE_AA);
  }
}

}  // namespace

cv::Point2d ModelView::Pixel(const Eigen::Vector3d& x) const {
  return origin + cv::Point2d((x - centre).dot(right) * scale, -(x - centre).dot(up) * scale);
}

std::string ModelView::Describe() const {
  // Rounded first, so that no "-0.00" appears.
  Eigen::Vector3d look = -Toward();
  for (int k = 0; k < 3; ++k) look(k) = std::round(look(k) * 100) / 100 + 0.0;
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), "%s along (%.2f, %.2f, %.2f)",
                from_above ? "top view from the cameras' up side" : "side view with the cameras' up at the top",
                look.x(), look.y(), look.z());
  return buffer;
}

ModelView ChooseModelView(const SparseModel& model, int size) {
  std::vector<Eigen::Vector3d> points, cameras;
  for (const auto& [id, p] : model.points3D) points.push_back(p.xyz);
  for (const auto& [id, image] : model.images) cameras.push_back(CameraCenter(image));
  // The scene's shape from its points; from the cameras too while it has almost none.
  std::vector<Eigen::Vector3d> shape = points;
  if (shape.size() < 3) shape.insert(shape.end(), cameras.begin(), cameras.end());
  ModelView view;
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: thinnest extent first
  axes.col(0) = Eigen::Vector3d::UnitZ();
  axes.col(2) = Eigen::Vector3d::UnitX();
  if (!shape.empty()) {
    for (const Eigen::Vector3d& x : shape) view.centre += x;
    view.centre /= static_cast<double>(shape.size());
  }
  if (shape.size() >= 3) {
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& x : shape) cov += (x - view.centre) * (x - view.centre).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // eigenvalues ascending
    if (eig.info() == Eigen::Success && eig.eigenvalues()(2) > 0) axes = eig.eigenvectors();
  }
  const Eigen::Vector3d thinnest = axes.col(0);
  const Eigen::Vector3d up = MeanCameraUp(model);
  const double along = up.dot(thinnest);
  const Eigen::Vector3d in_plane = up - along * thinnest;
  // Cameras looking every way (a scan all round an object) look at its middle:
  // their ring is what a top view shows.
  Eigen::Vector3d look = Eigen::Vector3d::Zero();
  for (const auto& [id, image] : model.images) look += CameraAxis(image, 2);
  const bool all_round = model.images.size() >= 3 && look.norm() < 0.5 * static_cast<double>(model.images.size());
  Eigen::Vector3d toward;
  if (std::abs(along) > in_plane.norm() || all_round) {
    // From above: down the points' thinnest extent where that is up (the
    // ground of a street), else down the cameras' up.
    view.from_above = true;
    toward = std::abs(along) > in_plane.norm() ? Eigen::Vector3d(along > 0 ? thinnest : -thinnest) : up;
    // The points' widest extent upright in the picture.
    Eigen::Vector3d vertical = axes.col(2) - axes.col(2).dot(toward) * toward;
    if (vertical.norm() < 1e-6) vertical = axes.col(1) - axes.col(1).dot(toward) * toward;
    view.up = CanonicalSign(vertical.normalized());
  } else {
    view.up = in_plane.normalized();
    // Seen from the cameras' side, as the photos see it.
    Eigen::Vector3d side = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& c : cameras) side += c - view.centre;
    toward = side.dot(thinnest) != 0 ? (side.dot(thinnest) > 0 ? thinnest : Eigen::Vector3d(-thinnest))
                                     : CanonicalSign(thinnest);
  }
  view.right = view.up.cross(toward).normalized();

  // Bounds from the 1st / 99th percentiles of the points, widened to hold the
  // cameras: a few stray points must not shrink the scene to a dot.
  double u0 = 0, u1 = 0, v0 = 0, v1 = 0;
  if (!points.empty()) {
    std::vector<double> us, vs;
    for (const Eigen::Vector3d& x : points) {
      us.push_back((x - view.centre).dot(view.right));
      vs.push_back((x - view.centre).dot(view.up));
    }
    u0 = Quantile(us, 0.01), u1 = Quantile(us, 0.99), v0 = Quantile(vs, 0.01), v1 = Quantile(vs, 0.99);
  }
  for (const Eigen::Vector3d& c : cameras) {
    u0 = std::min(u0, (c - view.centre).dot(view.right)), u1 = std::max(u1, (c - view.centre).dot(view.right));
    v0 = std::min(v0, (c - view.centre).dot(view.up)), v1 = std::max(v1, (c - view.centre).dot(view.up));
  }
  const double span = std::max({u1 - u0, v1 - v0, 1e-9});
  // Pyramids a twentieth of the scene, smaller where cameras stand closer.
  view.frustum_depth = 0.05 * span;
  if (cameras.size() >= 2) {
    std::vector<double> nearest;
    for (const Eigen::Vector3d& a : cameras) {
      double best = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& b : cameras)
        if (&a != &b) best = std::min(best, (a - b).norm());
      nearest.push_back(best);
    }
    view.frustum_depth = std::clamp(0.6 * Quantile(nearest, 0.5), 0.015 * span, view.frustum_depth);
  }
  const double margin = 0.06 * size, top = CaptionHeight(size);
  const double width = size - 2 * margin, height = size - top - margin;
  view.scale = std::min(width / std::max(u1 - u0, 1e-9), height / std::max(v1 - v0, 1e-9));
  if (!std::isfinite(view.scale) || view.scale > 1e12) view.scale = 1;
  // The bounds' middle at the drawing area's middle.
  view.origin = cv::Point2d(margin + width / 2 - (u0 + u1) / 2 * view.scale,
                            top + height / 2 + (v0 + v1) / 2 * view.scale);
  return view;
}

cv::Mat DrawModelView(const SparseModel& model, int size, const std::string& title) {
  cv::Mat canvas(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  const ModelView view = ChooseModelView(model, size);
  if (!model.points3D.empty() || !model.images.empty()) {
    // Far points first, so that nearer ones cover them.
    std::vector<std::pair<double, const Point3D*>> order;
    for (const auto& [id, p] : model.points3D) order.emplace_back(p.xyz.dot(view.Toward()), &p);
    std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    // Discs of a few pixels, larger for sparse models.
    const int radius = std::max(1, static_cast<int>(std::lround(size / 450.0))) + (order.size() < 5000 ? 1 : 0);
    for (const auto& [depth, p] : order) {
      const cv::Vec3b c = VisibleOnWhite(p->rgb);
      cv::circle(canvas, Round(view.Pixel(p->xyz)), radius, cv::Scalar(c[0], c[1], c[2]), cv::FILLED, cv::LINE_8);
    }
    for (const auto& [id, image] : model.images) DrawCamera(model, image, view, size, &canvas);
    DrawAxes(view, size, &canvas);
  }
  const int line = LineHeight(size);
  // The lines end left of the axes in the band's corner.
  const int width = size - CaptionHeight(size) - 20;
  const std::string caption = title + " (" + std::to_string(model.images.size()) + " cameras, " +
                              std::to_string(model.points3D.size()) + " points)";
  PutLine(caption, cv::Point(10, line), width, TextScale(size), cv::Scalar(0, 0, 0), &canvas);
  if (!model.points3D.empty() || !model.images.empty()) {
    const cv::Scalar grey(80, 80, 80);
    PutLine(view.Describe() + ", orthographic", cv::Point(10, 2 * line), width, 0.85 * TextScale(size), grey, &canvas);
    PutLine("red: cameras (pyramids open where they look, thick edge = image top)", cv::Point(10, 3 * line), width,
            0.85 * TextScale(size), grey, &canvas);
  }
  return canvas;
}

}  // namespace geodesc::colmap
