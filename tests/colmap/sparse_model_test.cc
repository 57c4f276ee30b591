#include "colmap/sparse_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "colmap/model_statistics.h"
#include "support/scoped_temp_dir.h"
#include "util/atomic_file.h"
#include "support/error_of.h"
#include "util/error.h"

namespace geodesc::colmap {
namespace {

namespace fs = std::filesystem;
using testing::ScopedTempDir;

using testing::ErrorOf;

SparseModel SmallModel() {
  SparseModel model;
  Camera pinhole;
  pinhole.camera_id = 1;
  pinhole.model_id = kPinhole;
  pinhole.width = 640;
  pinhole.height = 480;
  pinhole.params = {500.125, 501.5, 320.25, 239.75};
  Camera opencv;
  opencv.camera_id = 3;
  opencv.model_id = kOpenCV;
  opencv.width = 1024;
  opencv.height = 768;
  opencv.params = {800, 801, 512, 384, -0.1, 0.01, 1e-3, -2e-3};
  model.cameras[1] = pinhole;
  model.cameras[3] = opencv;

  Image a;
  a.image_id = 1;
  a.camera_id = 1;
  a.name = "a.png";
  a.qvec = Eigen::Vector4d(1, 0, 0, 0);
  a.tvec = Eigen::Vector3d(0.1, -0.2, 0.3);
  a.points2D = {{Eigen::Vector2d(10.5, 20.25), 7},
                {Eigen::Vector2d(30, 40), -1},
                {Eigen::Vector2d(1.0 / 3, 2.0 / 3), 9}};
  Image b;
  b.image_id = 4;
  b.camera_id = 3;
  b.name = "sub dir/b.png";
  b.qvec = Eigen::Vector4d(0.9, 0.1, -0.3, 0.2).normalized();
  b.tvec = Eigen::Vector3d(-1, 2, 0.5);
  b.points2D = {{Eigen::Vector2d(100.125, 200), 9}, {Eigen::Vector2d(5, 6), 7}};
  Image c;  // registered but sees nothing
  c.image_id = 5;
  c.camera_id = 3;
  c.name = "c.png";
  model.images[1] = a;
  model.images[4] = b;
  model.images[5] = c;

  Point3D p7;
  p7.point3D_id = 7;
  p7.xyz = Eigen::Vector3d(1.0 / 7, -2, 3);
  p7.rgb = {255, 0, 17};
  p7.error = 0.4;
  p7.track = {{1, 0}, {4, 1}};
  Point3D p9;
  p9.point3D_id = 9;
  p9.xyz = Eigen::Vector3d(4, 5, 6e-7);
  p9.rgb = {1, 2, 3};
  p9.error = 1.2;
  p9.track = {{1, 2}, {4, 0}};
  model.points3D[7] = p7;
  model.points3D[9] = p9;
  return model;
}

void ExpectEqual(const SparseModel& a, const SparseModel& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (const auto& [id, camera] : a.cameras) {
    const Camera& other = b.cameras.at(id);
    EXPECT_EQ(camera.camera_id, other.camera_id);
    EXPECT_EQ(camera.model_id, other.model_id);
    EXPECT_EQ(camera.width, other.width);
    EXPECT_EQ(camera.height, other.height);
    EXPECT_EQ(camera.params, other.params);
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (const auto& [id, image] : a.images) {
    const Image& other = b.images.at(id);
    EXPECT_EQ(image.image_id, other.image_id);
    EXPECT_EQ(image.qvec, other.qvec);
    EXPECT_EQ(image.tvec, other.tvec);
    EXPECT_EQ(image.camera_id, other.camera_id);
    EXPECT_EQ(image.name, other.name);
    ASSERT_EQ(image.points2D.size(), other.points2D.size());
    for (size_t i = 0; i < image.points2D.size(); ++i) {
      EXPECT_EQ(image.points2D[i].xy, other.points2D[i].xy);
      EXPECT_EQ(image.points2D[i].point3D_id, other.points2D[i].point3D_id);
    }
  }
  ASSERT_EQ(a.points3D.size(), b.points3D.size());
  for (const auto& [id, point] : a.points3D) {
    const Point3D& other = b.points3D.at(id);
    EXPECT_EQ(point.point3D_id, other.point3D_id);
    EXPECT_EQ(point.xyz, other.xyz);
    EXPECT_EQ(point.rgb, other.rgb);
    EXPECT_EQ(point.error, other.error);
    ASSERT_EQ(point.track.size(), other.track.size());
    for (size_t i = 0; i < point.track.size(); ++i) {
      EXPECT_EQ(point.track[i].image_id, other.track[i].image_id);
      EXPECT_EQ(point.track[i].point2D_idx, other.track[i].point2D_idx);
    }
  }
}

TEST(SparseModel, BinaryRoundTrip) {
  ScopedTempDir dir;
  const SparseModel model = SmallModel();
  WriteSparseModel(model, dir / "bin", ModelFormat::kBinary);
  EXPECT_EQ(DetectModelFormat(dir / "bin"), ModelFormat::kBinary);
  ExpectEqual(model, ReadSparseModel(dir / "bin"));
  // Layout spot check: the file starts with a uint64 count, then camera 1.
  const std::vector<uint8_t> bytes = ReadFileBytes(dir / "bin/cameras.bin");
  ASSERT_EQ(bytes.size(), 8u + (4 + 4 + 8 + 8 + 4 * 8) + (4 + 4 + 8 + 8 + 8 * 8));
  uint64_t count = 0;
  std::memcpy(&count, bytes.data(), 8);
  EXPECT_EQ(count, 2u);
}

TEST(SparseModel, TextRoundTrip) {
  ScopedTempDir dir;
  const SparseModel model = SmallModel();
  WriteSparseModel(model, dir / "txt", ModelFormat::kText);
  EXPECT_EQ(DetectModelFormat(dir / "txt"), ModelFormat::kText);
  ExpectEqual(model, ReadSparseModel(dir / "txt"));
  const std::string cameras = ReadFileText(dir / "txt/cameras.txt");
  EXPECT_NE(cameras.find("\n1 PINHOLE 640 480 500.125 501.5 320.25 239.75\n"), std::string::npos)
      << cameras;
}

TEST(SparseModel, ReadsHandWrittenText) {
  ScopedTempDir dir;
  fs::create_directories(dir / "m");
  WriteFileAtomic(dir / "m/cameras.txt", "# comment\n\n2 SIMPLE_RADIAL 100 80 90 50 40 0.01\r\n");
  WriteFileAtomic(dir / "m/images.txt",
                  "# Image list\n3 1 0 0 0 0 0 1 2 img.jpg\n10 20 -1 30.5 40.5 5\n"
                  "4 1 0 0 0 1 0 0 2 empty.jpg\n\n");
  WriteFileAtomic(dir / "m/points3D.txt", "5 0 0 1 10 20 30 0.5 3 1\n");
  const SparseModel model = ReadSparseModel(dir / "m");
  EXPECT_EQ(model.cameras.at(2).model_id, kSimpleRadial);
  EXPECT_EQ(model.images.at(3).points2D.size(), 2u);
  EXPECT_EQ(model.images.at(3).points2D[0].point3D_id, -1);
  EXPECT_EQ(model.images.at(3).points2D[1].point3D_id, 5);
  EXPECT_TRUE(model.images.at(4).points2D.empty());
  EXPECT_EQ(model.images.at(4).name, "empty.jpg");
  EXPECT_EQ(model.points3D.at(5).track.size(), 1u);
}

TEST(SparseModel, MissingDirectoriesAndFilesAreNamed) {
  ScopedTempDir dir;
  std::string error = ErrorOf([&] { ReadSparseModel(dir / "nope"); });
  EXPECT_NE(error.find("nope: model directory does not exist"), std::string::npos) << error;
  fs::create_directories(dir / "empty");
  error = ErrorOf([&] { ReadSparseModel(dir / "empty"); });
  EXPECT_NE(error.find("no COLMAP model"), std::string::npos) << error;
  WriteSparseModel(SmallModel(), dir / "partial", ModelFormat::kBinary);
  fs::remove(dir / "partial/points3D.bin");
  error = ErrorOf([&] { ReadSparseModel(dir / "partial"); });
  EXPECT_NE(error.find("incomplete COLMAP binary model, missing points3D.bin"), std::string::npos)
      << error;
  error = ErrorOf([&] { ReadSparseModel(dir / "partial", ModelFormat::kText); });
  EXPECT_NE(error.find("cameras.txt: no such file"), std::string::npos) << error;
}

// Plain write, no fsync: the truncation test writes hundreds of files.
void WriteBytes(const std::string& path, const std::vector<uint8_t>& bytes, size_t length) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(length));
}

// Every possible truncation of every binary file is rejected cleanly.
TEST(SparseModel, TruncatedBinaryFilesThrow) {
  ScopedTempDir dir;
  WriteSparseModel(SmallModel(), dir / "m", ModelFormat::kBinary);
  for (const char* name : {"cameras.bin", "images.bin", "points3D.bin"}) {
    const std::string path = dir / ("m/" + std::string(name));
    const std::vector<uint8_t> bytes = ReadFileBytes(path);
    for (size_t length = 0; length < bytes.size(); ++length) {
      WriteBytes(path, bytes, length);
      const std::string error = ErrorOf([&] { ReadSparseModel(dir / "m"); });
      EXPECT_NE(error.find(name), std::string::npos)
          << name << " cut to " << length << ": " << error;
    }
    WriteBytes(path, bytes, bytes.size());
  }
  EXPECT_EQ(ReadSparseModel(dir / "m").points3D.size(), 2u);
}

void Patch(const std::string& path, size_t offset, const void* data, size_t size) {
  std::vector<uint8_t> bytes = ReadFileBytes(path);
  ASSERT_LE(offset + size, bytes.size());
  std::memcpy(bytes.data() + offset, data, size);
  WriteFileAtomic(path, bytes.data(), bytes.size());
}

TEST(SparseModel, CorruptBinaryFilesThrow) {
  ScopedTempDir dir;
  const SparseModel model = SmallModel();
  auto fresh = [&] {
    fs::remove_all(dir / "m");
    WriteSparseModel(model, dir / "m", ModelFormat::kBinary);
  };

  fresh();  // an absurd count must not allocate
  const uint64_t huge = uint64_t(1) << 60;
  Patch(dir / "m/points3D.bin", 0, &huge, 8);
  std::string error = ErrorOf([&] { ReadSparseModel(dir / "m"); });
  EXPECT_NE(error.find("needs more bytes"), std::string::npos) << error;

  fresh();  // number of 2D points of the first image
  Patch(dir / "m/images.bin", 8 + 4 + 56 + 4 + 6, &huge, 8);
  error = ErrorOf([&] { ReadSparseModel(dir / "m"); });
  EXPECT_NE(error.find("number of 2D points"), std::string::npos) << error;

  fresh();
  const int32_t model_id = 99;
  Patch(dir / "m/cameras.bin", 8 + 4, &model_id, 4);
  error = ErrorOf([&] { ReadSparseModel(dir / "m"); });
  EXPECT_NE(error.find("unknown camera model id 99"), std::string::npos) << error;

  fresh();
  const double nan = std::nan("");
  Patch(dir / "m/points3D.bin", 8 + 8, &nan, 8);
  error = ErrorOf([&] { ReadSparseModel(dir / "m"); });
  EXPECT_NE(error.find("not finite"), std::string::npos) << error;

  fresh();  // track of point 7: (1, 0), (4, 1) -> (4, 100)
  const uint32_t index = 100;
  Patch(dir / "m/points3D.bin", 8 + 8 + 24 + 3 + 8 + 8 + 8 + 4, &index, 4);
  error = ErrorOf([&] { ReadSparseModel(dir / "m"); });
  EXPECT_NE(error.find("2D point index 100 is out of range for image 4"), std::string::npos)
      << error;

  fresh();  // trailing garbage
  std::vector<uint8_t> bytes = ReadFileBytes(dir / "m/cameras.bin");
  bytes.push_back(0);
  WriteFileAtomic(dir / "m/cameras.bin", bytes.data(), bytes.size());
  error = ErrorOf([&] { ReadSparseModel(dir / "m"); });
  EXPECT_NE(error.find("unexpected bytes"), std::string::npos) << error;
}

TEST(SparseModel, CorruptTextFilesThrow) {
  ScopedTempDir dir;
  WriteSparseModel(SmallModel(), dir / "m", ModelFormat::kText);
  const std::string good_cameras = ReadFileText(dir / "m/cameras.txt");
  WriteFileAtomic(dir / "m/cameras.txt", "1 FISHEYE_MAGIC 640 480 1 2 3\n");
  std::string error = ErrorOf([&] { ReadSparseModel(dir / "m"); });
  EXPECT_NE(error.find("cameras.txt:1: unknown COLMAP camera model 'FISHEYE_MAGIC'"),
            std::string::npos)
      << error;
  WriteFileAtomic(dir / "m/cameras.txt", "1 PINHOLE 640 480 1 2 3\n");
  error = ErrorOf([&] { ReadSparseModel(dir / "m"); });
  EXPECT_NE(error.find("needs 4 parameters"), std::string::npos) << error;
  WriteFileAtomic(dir / "m/cameras.txt", good_cameras);
  WriteFileAtomic(dir / "m/points3D.txt", "7 1 2 nan 0 0 0 0.5 1 0\n");
  error = ErrorOf([&] { ReadSparseModel(dir / "m"); });
  EXPECT_NE(error.find("points3D.txt:1: coordinate 'nan' is not a finite number"),
            std::string::npos)
      << error;
  WriteFileAtomic(dir / "m/points3D.txt", "7 1 2 3 0 0 0 0.5 1\n");
  error = ErrorOf([&] { ReadSparseModel(dir / "m"); });
  EXPECT_NE(error.find("points3D.txt:1: expected"), std::string::npos) << error;
}

TEST(SparseModel, Geometry) {
  Image image;
  // 90 degrees about z: world x -> camera y.
  image.qvec = Eigen::Vector4d(std::sqrt(0.5), 0, 0, std::sqrt(0.5));
  image.tvec = Eigen::Vector3d(1, 2, 3);
  const Eigen::Matrix3d R = QvecToRotation(image.qvec);
  EXPECT_TRUE((R * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d centre = CameraCenter(image);
  EXPECT_LT((R * centre + image.tvec).norm(), 1e-12);
  EXPECT_TRUE(centre.isApprox(Eigen::Vector3d(-2, 1, -3)));
  // Unnormalised quaternions are normalised.
  EXPECT_TRUE(QvecToRotation(image.qvec * 3).isApprox(R));

  Camera camera;
  camera.model_id = kSimplePinhole;
  camera.width = 100;
  camera.height = 100;
  camera.params = {100, 50, 50};
  // Camera-frame point (0.2, 0.1, 2) is world R^T (p - t).
  const Eigen::Vector3d world = R.transpose() * (Eigen::Vector3d(0.2, 0.1, 2) - image.tvec);
  const Eigen::Vector2d pixel = ProjectPoint(camera, image, world);
  EXPECT_NEAR(pixel.x(), 60, 1e-9);
  EXPECT_NEAR(pixel.y(), 55, 1e-9);
  // Behind the camera.
  const Eigen::Vector3d behind = R.transpose() * (Eigen::Vector3d(0, 0, -1) - image.tvec);
  EXPECT_TRUE(std::isnan(ProjectPoint(camera, image, behind).x()));
}

// Values by hand: camera-frame point (0.3, -0.2, 2) -> u = 0.15, v = -0.1, r2 = 0.0325.
TEST(CameraModel, ProjectionPerModel) {
  const Eigen::Vector3d p(0.3, -0.2, 2);
  auto project = [&](int model, std::vector<double> params) {
    Camera camera;
    camera.model_id = model;
    camera.width = 640;
    camera.height = 480;
    camera.params = std::move(params);
    return ProjectToPixel(camera, p);
  };
  Eigen::Vector2d x = project(kSimplePinhole, {500, 320, 240});
  EXPECT_NEAR(x.x(), 395, 1e-9);  // 500 * 0.15 + 320
  EXPECT_NEAR(x.y(), 190, 1e-9);  // 500 * -0.1 + 240
  x = project(kPinhole, {500, 400, 320, 240});
  EXPECT_NEAR(x.x(), 395, 1e-9);
  EXPECT_NEAR(x.y(), 200, 1e-9);  // 400 * -0.1 + 240
  // radial = 0.1 * 0.0325 = 0.00325
  x = project(kSimpleRadial, {500, 320, 240, 0.1});
  EXPECT_NEAR(x.x(), 320 + 500 * 0.15 * 1.00325, 1e-9);  // 395.24375
  EXPECT_NEAR(x.y(), 240 - 500 * 0.1 * 1.00325, 1e-9);   // 189.8375
  EXPECT_NEAR(x.x(), 395.24375, 1e-9);
  // radial = 0.1 * 0.0325 - 0.5 * 0.0325^2 = 0.00325 - 0.000528125 = 0.002721875
  x = project(kRadial, {500, 320, 240, 0.1, -0.5});
  EXPECT_NEAR(x.x(), 320 + 75 * 1.002721875, 1e-9);  // 395.204140625
  EXPECT_NEAR(x.y(), 240 - 50 * 1.002721875, 1e-9);  // 189.86390625
  // OPENCV: k1 0.1, k2 -0.5, p1 0.01, p2 -0.02; uv = -0.015.
  // du = 0.15 * 0.002721875 + 2 * 0.01 * -0.015 + -0.02 * (0.0325 + 2 * 0.0225)
  //    = 0.00040828125 - 0.0003 - 0.00155 = -0.00144171875
  // dv = -0.1 * 0.002721875 + 2 * -0.02 * -0.015 + 0.01 * (0.0325 + 2 * 0.01)
  //    = -0.0002721875 + 0.0006 + 0.000525 = 0.0008528125
  x = project(kOpenCV, {500, 400, 320, 240, 0.1, -0.5, 0.01, -0.02});
  EXPECT_NEAR(x.x(), 500 * (0.15 - 0.00144171875) + 320, 1e-9);  // 394.279140625
  EXPECT_NEAR(x.y(), 400 * (-0.1 + 0.0008528125) + 240, 1e-9);   // 200.341125
  EXPECT_NEAR(x.x(), 394.279140625, 1e-9);
  EXPECT_NEAR(x.y(), 200.341125, 1e-9);

  EXPECT_THROW(project(kFullOpenCV, std::vector<double>(12, 0.0)), Error);
  EXPECT_THROW(project(kPinhole, {500, 320, 240}), Error);
}

TEST(CameraModel, Table) {
  EXPECT_EQ(CameraModelIdFromName("SIMPLE_RADIAL"), 2);
  EXPECT_EQ(CameraModelName(4), "OPENCV");
  EXPECT_EQ(CameraModelNumParams(kRadial), 5);
  EXPECT_EQ(CameraModelNumParams(kOpenCV), 8);
  EXPECT_THROW(CameraModelIdFromName("BROWN"), Error);
  EXPECT_THROW(CameraModelName(11), Error);
  const Camera camera = DefaultSimpleRadialCamera(640, 480);
  EXPECT_EQ(camera.params, (std::vector<double>{768, 320, 240, 0}));
}

TEST(ModelStatistics, CountsAndMeans) {
  const SparseModel model = SmallModel();
  const ModelStatistics stats = ComputeStatistics(model);
  EXPECT_EQ(stats.num_cameras, 2u);
  EXPECT_EQ(stats.num_registered_images, 3u);
  EXPECT_EQ(stats.num_points3D, 2u);
  EXPECT_EQ(stats.num_observations, 4u);
  EXPECT_DOUBLE_EQ(stats.mean_track_length, 2);
  EXPECT_DOUBLE_EQ(stats.mean_observations_per_image, 4.0 / 3);
  EXPECT_DOUBLE_EQ(stats.mean_reprojection_error, 0.8);

  ScopedTempDir dir;
  SparseModel smaller = model;
  smaller.images.erase(5);
  WriteSparseModel(smaller, dir / "0", ModelFormat::kBinary);
  WriteSparseModel(model, dir / "1", ModelFormat::kBinary);
  const LargestModel largest = FindLargestModel({dir / "0", dir / "1"});
  EXPECT_EQ(largest.dir, dir / "1");
  EXPECT_EQ(largest.statistics.num_registered_images, 3u);
  EXPECT_THROW(FindLargestModel({}), Error);
}

}  // namespace
}  // namespace geodesc::colmap
