#include "colmap/sparse_model.h"

#include <Eigen/Geometry>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc::colmap {
namespace fs = std::filesystem;

namespace {

constexpr uint64_t kInvalidPoint3DId = std::numeric_limits<uint64_t>::max();
const char* const kModelFiles[] = {"cameras", "images", "points3D"};

// Smallest encodings in the binary format, used to reject counts that the
// remaining bytes cannot hold before allocating anything.
constexpr size_t kMinCameraBytes = 4 + 4 + 8 + 8 + 3 * 8;
constexpr size_t kMinImageBytes = 4 + 4 * 8 + 3 * 8 + 4 + 1 + 8;
constexpr size_t kPoint2DBytes = 8 + 8 + 8;
constexpr size_t kMinPoint3DBytes = 8 + 3 * 8 + 3 + 8 + 8;
constexpr size_t kTrackElementBytes = 4 + 4;

std::string ModelPath(const std::string& dir, const char* name, ModelFormat format) {
  return (fs::path(dir) / (std::string(name) + (format == ModelFormat::kBinary ? ".bin" : ".txt")))
      .string();
}

// --- binary ----------------------------------------------------------------

class ByteReader {
 public:
  explicit ByteReader(const std::string& path) : path_(path), bytes_(ReadFileBytes(path)) {}

  template <typename T>
  T Read(const char* what) {
    Check(remaining() >= sizeof(T), path_ + ": file is truncated (reading " + what + " at byte " +
                                        std::to_string(offset_) + ")");
    T value;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }

  double ReadFinite(const char* what) {
    const double value = Read<double>(what);
    Check(std::isfinite(value), path_ + ": " + what + " is not finite (byte " +
                                    std::to_string(offset_ - sizeof(double)) + ")");
    return value;
  }

  // A count of items that take at least `min_item_bytes` each.
  size_t ReadCount(const char* what, size_t min_item_bytes) {
    const uint64_t count = Read<uint64_t>(what);
    Check(count <= remaining() / min_item_bytes,
          path_ + ": " + what + " " + std::to_string(count) + " needs more bytes than the " +
              std::to_string(remaining()) + " left (file truncated or corrupt)");
    return static_cast<size_t>(count);
  }

  std::string ReadCString(const char* what) {
    const uint8_t* begin = bytes_.data() + offset_;
    const void* end = std::memchr(begin, 0, remaining());
    Check(end != nullptr, path_ + ": file is truncated (unterminated " + what + ")");
    const size_t length = static_cast<size_t>(static_cast<const uint8_t*>(end) - begin);
    std::string text(reinterpret_cast<const char*>(begin), length);
    offset_ += length + 1;
    return text;
  }

  size_t remaining() const { return bytes_.size() - offset_; }
  const std::string& path() const { return path_; }

  void CheckEnd() const {
    Check(remaining() == 0, path_ + ": " + std::to_string(remaining()) +
                                " unexpected bytes after the last record (corrupt file)");
  }

 private:
  std::string path_;
  std::vector<uint8_t> bytes_;
  size_t offset_ = 0;
};

class ByteWriter {
 public:
  template <typename T>
  void Write(const T& value) {
    const auto* p = reinterpret_cast<const uint8_t*>(&value);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  void WriteCString(const std::string& text) {
    bytes_.insert(bytes_.end(), text.begin(), text.end());
    bytes_.push_back(0);
  }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

void ReadCamerasBinary(const std::string& path, SparseModel* model) {
  ByteReader in(path);
  const size_t count = in.ReadCount("number of cameras", kMinCameraBytes);
  for (size_t i = 0; i < count; ++i) {
    Camera camera;
    camera.camera_id = in.Read<uint32_t>("camera id");
    const std::string context = path + ": camera " + std::to_string(camera.camera_id);
    camera.model_id = in.Read<int32_t>("camera model id");
    Check(IsKnownCameraModel(camera.model_id),
          context + ": unknown camera model id " + std::to_string(camera.model_id));
    const uint64_t width = in.Read<uint64_t>("camera width");
    const uint64_t height = in.Read<uint64_t>("camera height");
    Check(width > 0 && height > 0 &&
              width <= static_cast<uint64_t>(std::numeric_limits<int>::max()) &&
              height <= static_cast<uint64_t>(std::numeric_limits<int>::max()),
          context + ": invalid size " + std::to_string(width) + "x" + std::to_string(height));
    camera.width = static_cast<int>(width);
    camera.height = static_cast<int>(height);
    camera.params.resize(static_cast<size_t>(CameraModelNumParams(camera.model_id)));
    for (double& p : camera.params) p = in.ReadFinite("camera parameter");
    ValidateCamera(camera, context);
    Check(model->cameras.emplace(camera.camera_id, camera).second,
          context + ": duplicate camera id");
  }
  in.CheckEnd();
}

void ReadImagesBinary(const std::string& path, SparseModel* model) {
  ByteReader in(path);
  const size_t count = in.ReadCount("number of images", kMinImageBytes);
  for (size_t i = 0; i < count; ++i) {
    Image image;
    image.image_id = in.Read<uint32_t>("image id");
    const std::string context = path + ": image " + std::to_string(image.image_id);
    for (int k = 0; k < 4; ++k) image.qvec(k) = in.ReadFinite("image qvec");
    for (int k = 0; k < 3; ++k) image.tvec(k) = in.ReadFinite("image tvec");
    Check(image.qvec.norm() > 0, context + ": qvec is zero");
    image.camera_id = in.Read<uint32_t>("image camera id");
    image.name = in.ReadCString("image name");
    const size_t num_points = in.ReadCount("number of 2D points", kPoint2DBytes);
    image.points2D.resize(num_points);
    for (Point2D& point : image.points2D) {
      point.xy.x() = in.ReadFinite("2D point x");
      point.xy.y() = in.ReadFinite("2D point y");
      const uint64_t id = in.Read<uint64_t>("2D point's 3D point id");
      Check(id == kInvalidPoint3DId ||
                id <= static_cast<uint64_t>(std::numeric_limits<int64_t>::max()),
            context + ": invalid 3D point id " + std::to_string(id));
      point.point3D_id = id == kInvalidPoint3DId ? -1 : static_cast<int64_t>(id);
    }
    Check(model->images.emplace(image.image_id, std::move(image)).second,
          context + ": duplicate image id");
  }
  in.CheckEnd();
}

void ReadPoints3DBinary(const std::string& path, SparseModel* model) {
  ByteReader in(path);
  const size_t count = in.ReadCount("number of 3D points", kMinPoint3DBytes);
  for (size_t i = 0; i < count; ++i) {
    Point3D point;
    const uint64_t id = in.Read<uint64_t>("3D point id");
    Check(id <= static_cast<uint64_t>(std::numeric_limits<int64_t>::max()),
          path + ": invalid 3D point id " + std::to_string(id));
    point.point3D_id = static_cast<int64_t>(id);
    for (int k = 0; k < 3; ++k) point.xyz(k) = in.ReadFinite("3D point coordinate");
    for (uint8_t& c : point.rgb) c = in.Read<uint8_t>("3D point colour");
    point.error = in.ReadFinite("3D point error");
    const size_t track_length = in.ReadCount("track length", kTrackElementBytes);
    point.track.resize(track_length);
    for (TrackElement& element : point.track) {
      element.image_id = in.Read<uint32_t>("track image id");
      element.point2D_idx = in.Read<uint32_t>("track 2D point index");
    }
    Check(model->points3D.emplace(point.point3D_id, std::move(point)).second,
          path + ": duplicate 3D point id " + std::to_string(id));
  }
  in.CheckEnd();
}

void WriteCamerasBinary(const SparseModel& model, const std::string& path) {
  ByteWriter out;
  out.Write<uint64_t>(model.cameras.size());
  for (const auto& [id, camera] : model.cameras) {
    ValidateCamera(camera, path + ": camera " + std::to_string(id));
    out.Write<uint32_t>(id);
    out.Write<int32_t>(camera.model_id);
    out.Write<uint64_t>(static_cast<uint64_t>(camera.width));
    out.Write<uint64_t>(static_cast<uint64_t>(camera.height));
    for (double p : camera.params) out.Write<double>(p);
  }
  WriteFileAtomic(path, out.bytes().data(), out.bytes().size());
}

void WriteImagesBinary(const SparseModel& model, const std::string& path) {
  ByteWriter out;
  out.Write<uint64_t>(model.images.size());
  for (const auto& [id, image] : model.images) {
    out.Write<uint32_t>(id);
    for (int k = 0; k < 4; ++k) out.Write<double>(image.qvec(k));
    for (int k = 0; k < 3; ++k) out.Write<double>(image.tvec(k));
    out.Write<uint32_t>(image.camera_id);
    out.WriteCString(image.name);
    out.Write<uint64_t>(image.points2D.size());
    for (const Point2D& point : image.points2D) {
      out.Write<double>(point.xy.x());
      out.Write<double>(point.xy.y());
      out.Write<uint64_t>(point.point3D_id < 0 ? kInvalidPoint3DId
                                               : static_cast<uint64_t>(point.point3D_id));
    }
  }
  WriteFileAtomic(path, out.bytes().data(), out.bytes().size());
}

void WritePoints3DBinary(const SparseModel& model, const std::string& path) {
  ByteWriter out;
  out.Write<uint64_t>(model.points3D.size());
  for (const auto& [id, point] : model.points3D) {
    out.Write<uint64_t>(static_cast<uint64_t>(id));
    for (int k = 0; k < 3; ++k) out.Write<double>(point.xyz(k));
    for (uint8_t c : point.rgb) out.Write<uint8_t>(c);
    out.Write<double>(point.error);
    out.Write<uint64_t>(point.track.size());
    for (const TrackElement& element : point.track) {
      out.Write<uint32_t>(element.image_id);
      out.Write<uint32_t>(element.point2D_idx);
    }
  }
  WriteFileAtomic(path, out.bytes().data(), out.bytes().size());
}

// --- text ------------------------------------------------------------------

// Splits a text file into lines, remembering numbers for error messages.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), in_(ReadFileText(path)) {}

  // Next line that is neither empty nor a comment; false at the end.
  bool NextData(std::string* line) {
    while (NextRaw(line)) {
      const size_t first = line->find_first_not_of(" \t\r");
      if (first != std::string::npos && (*line)[first] != '#') return true;
    }
    return false;
  }
  // Next line whatever it holds (an image's point line may be empty).
  bool NextRaw(std::string* line) {
    if (!std::getline(in_, *line)) return false;
    ++line_number_;
    if (!line->empty() && line->back() == '\r') line->pop_back();
    return true;
  }
  std::string where() const { return path_ + ":" + std::to_string(line_number_); }

 private:
  std::string path_;
  std::istringstream in_;
  int line_number_ = 0;
};

std::vector<std::string> Tokens(const std::string& line) {
  std::vector<std::string> tokens;
  std::istringstream in(line);
  std::string token;
  while (in >> token) tokens.push_back(token);
  return tokens;
}

double ParseDouble(const std::string& token, const std::string& where, const char* what) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(token.c_str(), &end);
  Check(end != token.c_str() && *end == '\0' && std::isfinite(value),
        where + ": " + what + " '" + token + "' is not a finite number");
  return value;
}

int64_t ParseInt(const std::string& token, const std::string& where, const char* what, int64_t min,
                 int64_t max) {
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(token.c_str(), &end, 10);
  Check(end != token.c_str() && *end == '\0' && errno == 0 && value >= min && value <= max,
        where + ": " + what + " '" + token + "' is not an integer in [" + std::to_string(min) +
            ", " + std::to_string(max) + "]");
  return value;
}

constexpr int64_t kMaxUint32 = std::numeric_limits<uint32_t>::max();
constexpr int64_t kMaxInt64 = std::numeric_limits<int64_t>::max();

void ReadCamerasText(const std::string& path, SparseModel* model) {
  LineReader in(path);
  std::string line;
  while (in.NextData(&line)) {
    const std::vector<std::string> t = Tokens(line);
    const std::string where = in.where();
    Check(t.size() >= 4, where + ": expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS...");
    Camera camera;
    camera.camera_id = static_cast<uint32_t>(ParseInt(t[0], where, "camera id", 0, kMaxUint32));
    try {
      camera.model_id = CameraModelIdFromName(t[1]);
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
    camera.width =
        static_cast<int>(ParseInt(t[2], where, "width", 1, std::numeric_limits<int>::max()));
    camera.height =
        static_cast<int>(ParseInt(t[3], where, "height", 1, std::numeric_limits<int>::max()));
    for (size_t i = 4; i < t.size(); ++i)
      camera.params.push_back(ParseDouble(t[i], where, "parameter"));
    ValidateCamera(camera, where);
    Check(model->cameras.emplace(camera.camera_id, camera).second, where + ": duplicate camera id");
  }
}

void ReadImagesText(const std::string& path, SparseModel* model) {
  LineReader in(path);
  std::string line;
  while (in.NextData(&line)) {
    std::istringstream fields(line);
    std::vector<std::string> t(9);
    for (std::string& token : t) fields >> token;
    std::string name;
    std::getline(fields, name);
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    const std::string where = in.where();
    Check(!t[8].empty() && !name.empty(),
          where + ": expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    Image image;
    image.image_id = static_cast<uint32_t>(ParseInt(t[0], where, "image id", 0, kMaxUint32));
    for (int k = 0; k < 4; ++k) image.qvec(k) = ParseDouble(t[1 + k], where, "qvec");
    for (int k = 0; k < 3; ++k) image.tvec(k) = ParseDouble(t[5 + k], where, "tvec");
    Check(image.qvec.norm() > 0, where + ": qvec is zero");
    image.camera_id = static_cast<uint32_t>(ParseInt(t[8], where, "camera id", 0, kMaxUint32));
    image.name = name;
    // The points line always follows, possibly empty.
    std::string points_line;
    if (in.NextRaw(&points_line)) {
      const std::vector<std::string> p = Tokens(points_line);
      const std::string points_where = in.where();
      Check(p.size() % 3 == 0, points_where + ": expected X Y POINT3D_ID triplets");
      image.points2D.resize(p.size() / 3);
      for (size_t i = 0; i < image.points2D.size(); ++i) {
        Point2D& point = image.points2D[i];
        point.xy.x() = ParseDouble(p[3 * i], points_where, "x");
        point.xy.y() = ParseDouble(p[3 * i + 1], points_where, "y");
        point.point3D_id = ParseInt(p[3 * i + 2], points_where, "3D point id", -1, kMaxInt64);
      }
    }
    Check(model->images.emplace(image.image_id, std::move(image)).second,
          where + ": duplicate image id");
  }
}

void ReadPoints3DText(const std::string& path, SparseModel* model) {
  LineReader in(path);
  std::string line;
  while (in.NextData(&line)) {
    const std::vector<std::string> t = Tokens(line);
    const std::string where = in.where();
    Check(t.size() >= 8 && (t.size() - 8) % 2 == 0,
          where + ": expected POINT3D_ID X Y Z R G B ERROR (IMAGE_ID POINT2D_IDX)...");
    Point3D point;
    point.point3D_id = ParseInt(t[0], where, "3D point id", 0, kMaxInt64);
    for (int k = 0; k < 3; ++k) point.xyz(k) = ParseDouble(t[1 + k], where, "coordinate");
    for (int k = 0; k < 3; ++k)
      point.rgb[k] = static_cast<uint8_t>(ParseInt(t[4 + k], where, "colour", 0, 255));
    point.error = ParseDouble(t[7], where, "error");
    point.track.resize((t.size() - 8) / 2);
    for (size_t i = 0; i < point.track.size(); ++i) {
      point.track[i].image_id =
          static_cast<uint32_t>(ParseInt(t[8 + 2 * i], where, "track image id", 0, kMaxUint32));
      point.track[i].point2D_idx = static_cast<uint32_t>(
          ParseInt(t[9 + 2 * i], where, "track 2D point index", 0, kMaxUint32));
    }
    Check(model->points3D.emplace(point.point3D_id, std::move(point)).second,
          where + ": duplicate 3D point id");
  }
}

std::ostringstream TextStream() {
  std::ostringstream out;
  out.precision(17);  // round-trips doubles exactly
  return out;
}

void WriteCamerasText(const SparseModel& model, const std::string& path) {
  std::ostringstream out = TextStream();
  out << "# Camera list with one line of data per camera:\n"
      << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
      << "# Number of cameras: " << model.cameras.size() << "\n";
  for (const auto& [id, camera] : model.cameras) {
    ValidateCamera(camera, path + ": camera " + std::to_string(id));
    out << id << " " << CameraModelName(camera.model_id) << " " << camera.width << " "
        << camera.height;
    for (double p : camera.params) out << " " << p;
    out << "\n";
  }
  WriteFileAtomic(path, out.str());
}

void WriteImagesText(const SparseModel& model, const std::string& path) {
  size_t observations = 0;
  for (const auto& [id, image] : model.images) {
    for (const Point2D& point : image.points2D) observations += point.point3D_id >= 0;
  }
  std::ostringstream out = TextStream();
  out << "# Image list with two lines of data per image:\n"
      << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      << "# Number of images: " << model.images.size() << ", mean observations per image: "
      << (model.images.empty() ? 0.0 : double(observations) / model.images.size()) << "\n";
  for (const auto& [id, image] : model.images) {
    out << id;
    for (int k = 0; k < 4; ++k) out << " " << image.qvec(k);
    for (int k = 0; k < 3; ++k) out << " " << image.tvec(k);
    out << " " << image.camera_id << " " << image.name << "\n";
    for (size_t i = 0; i < image.points2D.size(); ++i) {
      const Point2D& point = image.points2D[i];
      out << (i ? " " : "") << point.xy.x() << " " << point.xy.y() << " " << point.point3D_id;
    }
    out << "\n";
  }
  WriteFileAtomic(path, out.str());
}

void WritePoints3DText(const SparseModel& model, const std::string& path) {
  size_t track_total = 0;
  for (const auto& [id, point] : model.points3D) track_total += point.track.size();
  std::ostringstream out = TextStream();
  out << "# 3D point list with one line of data per point:\n"
      << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      << "# Number of points: " << model.points3D.size() << ", mean track length: "
      << (model.points3D.empty() ? 0.0 : double(track_total) / model.points3D.size()) << "\n";
  for (const auto& [id, point] : model.points3D) {
    out << id << " " << point.xyz.x() << " " << point.xyz.y() << " " << point.xyz.z() << " "
        << int(point.rgb[0]) << " " << int(point.rgb[1]) << " " << int(point.rgb[2]) << " "
        << point.error;
    for (const TrackElement& element : point.track)
      out << " " << element.image_id << " " << element.point2D_idx;
    out << "\n";
  }
  WriteFileAtomic(path, out.str());
}

}  // namespace

ModelFormat DetectModelFormat(const std::string& dir) {
  std::error_code ec;
  Check(fs::exists(dir, ec), dir + ": model directory does not exist");
  Check(fs::is_directory(dir, ec),
        dir + ": is not a directory (expected a COLMAP model directory)");
  std::string missing[2];
  int num_missing[2] = {0, 0};
  const ModelFormat formats[2] = {ModelFormat::kBinary, ModelFormat::kText};
  for (int f = 0; f < 2; ++f) {
    for (const char* name : kModelFiles) {
      const std::string path = ModelPath(dir, name, formats[f]);
      if (!fs::is_regular_file(path, ec)) {
        missing[f] += (num_missing[f]++ ? ", " : "") + fs::path(path).filename().string();
      }
    }
    if (num_missing[f] == 0) return formats[f];
  }
  for (int f = 0; f < 2; ++f) {
    if (num_missing[f] < 3) {
      throw Error(dir + ": incomplete COLMAP " + (f == 0 ? "binary" : "text") + " model, missing " +
                  missing[f]);
    }
  }
  throw Error(dir + ": no COLMAP model (expected cameras, images and points3D as .bin or .txt)");
}

SparseModel ReadSparseModel(const std::string& dir) {
  return ReadSparseModel(dir, DetectModelFormat(dir));
}

SparseModel ReadSparseModel(const std::string& dir, ModelFormat format) {
  SparseModel model;
  if (format == ModelFormat::kBinary) {
    ReadCamerasBinary(ModelPath(dir, "cameras", format), &model);
    ReadImagesBinary(ModelPath(dir, "images", format), &model);
    ReadPoints3DBinary(ModelPath(dir, "points3D", format), &model);
  } else {
    ReadCamerasText(ModelPath(dir, "cameras", format), &model);
    ReadImagesText(ModelPath(dir, "images", format), &model);
    ReadPoints3DText(ModelPath(dir, "points3D", format), &model);
  }
  ValidateSparseModel(model, dir);
  return model;
}

void WriteSparseModel(const SparseModel& model, const std::string& dir, ModelFormat format) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  Check(fs::is_directory(dir, ec), dir + ": cannot create model directory");
  if (format == ModelFormat::kBinary) {
    WriteCamerasBinary(model, ModelPath(dir, "cameras", format));
    WriteImagesBinary(model, ModelPath(dir, "images", format));
    WritePoints3DBinary(model, ModelPath(dir, "points3D", format));
  } else {
    WriteCamerasText(model, ModelPath(dir, "cameras", format));
    WriteImagesText(model, ModelPath(dir, "images", format));
    WritePoints3DText(model, ModelPath(dir, "points3D", format));
  }
}

void ValidateSparseModel(const SparseModel& model, const std::string& context) {
  for (const auto& [id, image] : model.images) {
    const std::string where = context + ": image " + std::to_string(id);
    Check(model.cameras.count(image.camera_id) == 1,
          where + " refers to missing camera " + std::to_string(image.camera_id));
    for (const Point2D& point : image.points2D) {
      Check(point.point3D_id < 0 || model.points3D.count(point.point3D_id) == 1,
            where + " refers to missing 3D point " + std::to_string(point.point3D_id));
    }
  }
  for (const auto& [id, point] : model.points3D) {
    const std::string where = context + ": 3D point " + std::to_string(id);
    for (const TrackElement& element : point.track) {
      const auto image = model.images.find(element.image_id);
      Check(image != model.images.end(),
            where + " is seen by missing image " + std::to_string(element.image_id));
      Check(element.point2D_idx < image->second.points2D.size(),
            where + ": 2D point index " + std::to_string(element.point2D_idx) +
                " is out of range for image " + std::to_string(element.image_id) + " (" +
                std::to_string(image->second.points2D.size()) + " points)");
    }
  }
}

Eigen::Matrix3d QvecToRotation(const Eigen::Vector4d& qvec) {
  const Eigen::Quaterniond q(qvec(0), qvec(1), qvec(2), qvec(3));
  return q.normalized().toRotationMatrix();
}

Eigen::Vector3d CameraCenter(const Image& image) {
  return -QvecToRotation(image.qvec).transpose() * image.tvec;
}

Eigen::Vector2d ProjectPoint(const Camera& camera, const Image& image, const Eigen::Vector3d& X) {
  return ProjectToPixel(camera, QvecToRotation(image.qvec) * X + image.tvec);
}

}  // namespace geodesc::colmap
