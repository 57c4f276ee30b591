#include "colmap/database.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <Eigen/Geometry>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <tuple>

#include "colmap/colmap_runner.h"
#include "features/patch_sampler.h"
#include "support/scoped_temp_dir.h"
#include "support/error_of.h"
#include "util/error.h"

namespace geodesc::colmap {
namespace {

using testing::ScopedTempDir;

// A raw connection for poking at the file behind the Database's back.
class RawConnection {
 public:
  explicit RawConnection(const std::string& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK);
  }
  ~RawConnection() { sqlite3_close(db_); }
  int Exec(const std::string& sql) {
    return sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr);
  }
  std::vector<uint8_t> Blob(const std::string& sql) {
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK);
    std::vector<uint8_t> bytes;
    if (sqlite3_step(stmt) == SQLITE_ROW) {
      const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(stmt, 0));
      bytes.assign(p, p + sqlite3_column_bytes(stmt, 0));
    }
    sqlite3_finalize(stmt);
    return bytes;
  }
  // (type, name, sql) of every schema object.
  std::set<std::tuple<std::string, std::string, std::string>> Schema() {
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(db_, "SELECT type, name, IFNULL(sql, '') FROM sqlite_master", -1, &stmt,
                       nullptr);
    std::set<std::tuple<std::string, std::string, std::string>> schema;
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      schema.emplace(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0)),
                     reinterpret_cast<const char*>(sqlite3_column_text(stmt, 1)),
                     reinterpret_cast<const char*>(sqlite3_column_text(stmt, 2)));
    }
    sqlite3_finalize(stmt);
    return schema;
  }
  int64_t Int(const std::string& sql) {
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr);
    int64_t value = sqlite3_step(stmt) == SQLITE_ROW ? sqlite3_column_int64(stmt, 0) : -1;
    sqlite3_finalize(stmt);
    return value;
  }

 private:
  sqlite3* db_ = nullptr;
};

using testing::ErrorOf;

Keypoints SomeKeypoints(int n) {
  Keypoints keypoints(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    keypoints[i].x = 10.25f + i;
    keypoints[i].y = 20.5f + 2 * i;
    keypoints[i].scale = 1.5f + 0.1f * i;
    keypoints[i].orientation = -3.0f + 0.25f * i;
  }
  return keypoints;
}

TEST(ColmapDatabase, PairIds) {
  EXPECT_EQ(ImagePairToPairId(1, 2), 2147483647ull + 2);
  EXPECT_EQ(ImagePairToPairId(2, 1), ImagePairToPairId(1, 2));
  EXPECT_EQ(PairIdToImagePair(ImagePairToPairId(7, 3)), std::make_pair(3u, 7u));
  EXPECT_EQ(PairIdToImagePair(ImagePairToPairId(2147483646u, 5)), std::make_pair(5u, 2147483646u));
}

TEST(ColmapDatabase, SchemaMatchesColmap) {
  ScopedTempDir dir;
  Database::Create(dir / "ours.db");
  const auto ours = RawConnection(dir / "ours.db").Schema();
  for (const char* table :
       {"cameras", "images", "keypoints", "descriptors", "matches", "two_view_geometries"}) {
    bool found = false;
    for (const auto& [type, name, sql] : ours) found |= type == "table" && name == table;
    EXPECT_TRUE(found) << table;
  }
  EXPECT_EQ(RawConnection(dir / "ours.db").Int("PRAGMA user_version"), 3800);
  EXPECT_EQ(RawConnection(dir / "ours.db")
                .Int("SELECT COUNT(*) FROM sqlite_master WHERE name = 'index_name'"),
            1);

  if (FindColmapOrEmpty().empty())
    GTEST_SKIP() << "colmap not on PATH: schema not compared with COLMAP's";
  ColmapRunner runner(dir / "logs");
  runner.Run("database_creator", {"--database_path", dir / "theirs.db"});
  EXPECT_EQ(ours, RawConnection(dir / "theirs.db").Schema());
  // And COLMAP's file is one we can open.
  Database theirs = Database::Open(dir / "theirs.db", true);
  EXPECT_EQ(theirs.NumRows(DatabaseTable::kImages), 0);
}

TEST(ColmapDatabase, RoundTrip) {
  ScopedTempDir dir;
  const std::string path = dir / "db.db";
  const Keypoints keypoints1 = SomeKeypoints(5), keypoints2 = SomeKeypoints(3);
  std::vector<uint8_t> descriptors(5 * 128);
  for (size_t i = 0; i < descriptors.size(); ++i) descriptors[i] = static_cast<uint8_t>(i * 7);
  const FeatureMatches matches = {{0, 2}, {1, 0}, {4, 1}};  // keypoint in image 2 -> in image 1
  {
    Database db = Database::Create(path);
    Camera pinhole;
    pinhole.model_id = kPinhole;
    pinhole.width = 640;
    pinhole.height = 480;
    pinhole.params = {500, 510, 320, 240};
    pinhole.prior_focal_length = true;
    EXPECT_EQ(db.AddCamera(pinhole), 1u);
    Camera radial = DefaultSimpleRadialCamera(1000, 800);
    radial.camera_id = 7;
    EXPECT_EQ(db.AddCamera(radial), 7u);
    Transaction transaction(db);
    EXPECT_EQ(db.AddImage("a.png", 1), 1u);
    EXPECT_EQ(db.AddImage("dir/b.png", 7), 2u);
    EXPECT_EQ(db.AddImage("c.png", 7, 5), 5u);
    db.WriteKeypoints(1, keypoints1);
    db.WriteKeypoints(2, keypoints2);
    db.WriteDescriptors(1, descriptors.data(), 5, 128);
    db.WriteMatches(2, 1, matches);
    transaction.Commit();
  }
  // COLMAP's pixel convention and column order in the file itself: for a
  // circle, FeatureKeypoint(x, y, scale, orientation)'s 6 columns.
  {
    RawConnection raw(path);
    EXPECT_EQ(raw.Int("SELECT cols FROM keypoints WHERE image_id = 1"), 6);
    const std::vector<uint8_t> blob = raw.Blob("SELECT data FROM keypoints WHERE image_id = 1");
    ASSERT_EQ(blob.size(), 5u * 6 * sizeof(float));
    const float* values = reinterpret_cast<const float*>(blob.data());
    const float s = keypoints1[0].scale, theta = keypoints1[0].orientation;
    EXPECT_FLOAT_EQ(values[0], keypoints1[0].x + 0.5f);
    EXPECT_FLOAT_EQ(values[1], keypoints1[0].y + 0.5f);
    EXPECT_FLOAT_EQ(values[2], s * std::cos(theta));
    EXPECT_FLOAT_EQ(values[3], -s * std::sin(theta));
    EXPECT_FLOAT_EQ(values[4], s * std::sin(theta));
    EXPECT_FLOAT_EQ(values[5], s * std::cos(theta));
    const std::vector<uint8_t> match_blob = raw.Blob("SELECT data FROM matches WHERE pair_id = " +
                                                     std::to_string(ImagePairToPairId(1, 2)));
    ASSERT_EQ(match_blob.size(), 3u * 2 * sizeof(uint32_t));
    const uint32_t* m = reinterpret_cast<const uint32_t*>(match_blob.data());
    EXPECT_EQ(m[0], 2u);  // stored as (image 1, image 2)
    EXPECT_EQ(m[1], 0u);
  }
  Database db = Database::Open(path, true);
  const std::vector<Camera> cameras = db.ReadCameras();
  ASSERT_EQ(cameras.size(), 2u);
  EXPECT_EQ(cameras[0].camera_id, 1u);
  EXPECT_EQ(cameras[0].model_id, kPinhole);
  EXPECT_EQ(cameras[0].params, (std::vector<double>{500, 510, 320, 240}));
  EXPECT_TRUE(cameras[0].prior_focal_length);
  EXPECT_EQ(cameras[1].camera_id, 7u);
  EXPECT_EQ(cameras[1].model_id, kSimpleRadial);
  EXPECT_EQ(cameras[1].width, 1000);
  EXPECT_EQ(cameras[1].params, (std::vector<double>{1200, 500, 400, 0}));
  EXPECT_FALSE(cameras[1].prior_focal_length);

  const std::vector<DatabaseImage> images = db.ReadImages();
  ASSERT_EQ(images.size(), 3u);
  EXPECT_EQ(images[1].image_id, 2u);
  EXPECT_EQ(images[1].name, "dir/b.png");
  EXPECT_EQ(images[1].camera_id, 7u);
  EXPECT_EQ(images[2].image_id, 5u);
  ASSERT_TRUE(db.FindImage("c.png").has_value());
  EXPECT_EQ(db.FindImage("c.png")->image_id, 5u);
  EXPECT_FALSE(db.FindImage("nope.png").has_value());

  const Keypoints read1 = db.ReadKeypoints(1);
  ASSERT_EQ(read1.size(), keypoints1.size());
  for (size_t i = 0; i < read1.size(); ++i) {
    EXPECT_FLOAT_EQ(read1[i].x, keypoints1[i].x);
    EXPECT_FLOAT_EQ(read1[i].y, keypoints1[i].y);
    EXPECT_NEAR(read1[i].scale, keypoints1[i].scale, 1e-5);
    EXPECT_NEAR(read1[i].orientation, keypoints1[i].orientation, 1e-5);
    EXPECT_FALSE(read1[i].HasAffineShape());
  }
  EXPECT_EQ(db.ReadKeypoints(2).size(), 3u);
  EXPECT_TRUE(db.ReadKeypoints(5).empty());

  const DescriptorMatrix d = db.ReadDescriptors(1);
  EXPECT_EQ(d.rows, 5);
  EXPECT_EQ(d.cols, 128);
  EXPECT_EQ(d.data, descriptors);
  EXPECT_EQ(db.ReadDescriptors(2).rows, 0);

  EXPECT_EQ(db.ReadMatches(2, 1), matches);
  const FeatureMatches swapped = db.ReadMatches(1, 2);
  ASSERT_EQ(swapped.size(), 3u);
  EXPECT_EQ(swapped[0], (FeatureMatch{2, 0}));
  EXPECT_TRUE(db.ReadMatches(1, 5).empty());

  const std::vector<ImagePairInfo> pairs = db.ListMatchedPairs();
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].image_id1, 1u);
  EXPECT_EQ(pairs[0].image_id2, 2u);
  EXPECT_EQ(pairs[0].num_matches, 3);

  EXPECT_EQ(db.NumRows(DatabaseTable::kCameras), 2);
  EXPECT_EQ(db.NumRows(DatabaseTable::kImages), 3);
  EXPECT_EQ(db.NumRows(DatabaseTable::kKeypoints), 2);
  EXPECT_EQ(db.NumKeypoints(), static_cast<int64_t>(keypoints1.size() + keypoints2.size()));
  EXPECT_EQ(db.NumRows(DatabaseTable::kDescriptors), 1);
  EXPECT_EQ(db.NumRows(DatabaseTable::kMatches), 1);
  EXPECT_EQ(db.NumRows(DatabaseTable::kTwoViewGeometries), 0);
}

TEST(ColmapDatabase, TwoViewGeometrySeenFromEitherImage) {
  ScopedTempDir dir;
  Database db = Database::Create(dir / "db.db");
  db.AddCamera(DefaultSimpleRadialCamera(100, 100));
  db.AddImage("a", 1);
  db.AddImage("b", 1);
  TwoViewGeometry g;
  g.config = kCalibrated;
  g.inlier_matches = {{3, 4}, {5, 6}};
  g.F << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  g.E << 9, 8, 7, 6, 5, 4, 3, 2, 1;
  g.H << 2, 0, 1, 0, 2, 0, 0, 0, 1;
  const double c = std::cos(0.3), s = std::sin(0.3);
  g.qvec << c, s, 0, 0;  // 0.6 rad about x
  g.tvec << 1, 2, 3;
  db.WriteTwoViewGeometry(1, 2, g);

  const TwoViewGeometry same = db.ReadTwoViewGeometry(1, 2);
  EXPECT_EQ(same.config, kCalibrated);
  EXPECT_EQ(same.inlier_matches, g.inlier_matches);
  EXPECT_TRUE(same.F.isApprox(g.F));
  EXPECT_TRUE(same.tvec.isApprox(g.tvec));

  const TwoViewGeometry other = db.ReadTwoViewGeometry(2, 1);
  EXPECT_EQ(other.inlier_matches, (FeatureMatches{{4, 3}, {6, 5}}));
  EXPECT_TRUE(other.F.isApprox(g.F.transpose()));
  EXPECT_TRUE(other.E.isApprox(g.E.transpose()));
  EXPECT_TRUE((other.H * g.H).isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_TRUE(other.qvec.isApprox(Eigen::Vector4d(c, -s, 0, 0)));
  // Composing the relative pose with its inverse gives the identity: R2 (R1 x + t1) + t2 = x.
  const Eigen::Matrix3d R1 = Eigen::Quaterniond(c, s, 0, 0).toRotationMatrix();
  const Eigen::Matrix3d R2 = Eigen::Quaterniond(c, -s, 0, 0).toRotationMatrix();
  EXPECT_LT((R2 * g.tvec + other.tvec).norm(), 1e-12);
  EXPECT_TRUE((R2 * R1).isApprox(Eigen::Matrix3d::Identity()));

  EXPECT_EQ(db.ReadTwoViewGeometry(1, 3).config, kUndefined);
  const auto listed = db.ListTwoViewGeometries();
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0].num_matches, 2);
  EXPECT_EQ(listed[0].config, kCalibrated);
  EXPECT_EQ(db.NumVerifiedImagePairs(), 1);
}

TEST(ColmapDatabase, ReadsColmapAffineKeypoints) {
  ScopedTempDir dir;
  const std::string path = dir / "db.db";
  {
    Database db = Database::Create(path);
    db.AddCamera(DefaultSimpleRadialCamera(100, 100));
    db.AddImage("a", 1);
  }
  // COLMAP's own 6-column keypoint: scale 2, orientation 0.5 rad.
  const float a = 2 * std::cos(0.5f), b = 2 * std::sin(0.5f);
  const float row[6] = {10.5f, 20.5f, a, -b, b, a};
  {
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(raw, "INSERT INTO keypoints VALUES(1, 1, 6, ?)", -1, &stmt, nullptr);
    sqlite3_bind_blob(stmt, 1, row, sizeof(row), SQLITE_STATIC);
    EXPECT_EQ(sqlite3_step(stmt), SQLITE_DONE);
    sqlite3_finalize(stmt);
    sqlite3_close(raw);
  }
  const Keypoints keypoints = Database::Open(path, true).ReadKeypoints(1);
  ASSERT_EQ(keypoints.size(), 1u);
  EXPECT_FLOAT_EQ(keypoints[0].x, 10);
  EXPECT_FLOAT_EQ(keypoints[0].y, 20);
  EXPECT_NEAR(keypoints[0].scale, 2, 1e-5);
  EXPECT_NEAR(keypoints[0].orientation, 0.5, 1e-5);
}

// Writes a keypoints row as another writer would (COLMAP, an older geodesc).
void InsertKeypointRow(const std::string& path, uint32_t image_id, int rows, int cols,
                       const std::vector<float>& values) {
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(raw, "INSERT OR REPLACE INTO keypoints VALUES(?, ?, ?, ?)", -1, &stmt, nullptr),
            SQLITE_OK);
  sqlite3_bind_int64(stmt, 1, image_id);
  sqlite3_bind_int(stmt, 2, rows);
  sqlite3_bind_int(stmt, 3, cols);
  sqlite3_bind_blob(stmt, 4, values.data(), static_cast<int>(values.size() * sizeof(float)), SQLITE_TRANSIENT);
  EXPECT_EQ(sqlite3_step(stmt), SQLITE_DONE);
  sqlite3_finalize(stmt);
  sqlite3_close(raw);
}

// The difference of two angles, in [0, pi].
double AngleBetween(double a, double b) { return std::abs(std::remainder(a - b, 2 * M_PI)); }

// A similarity keypoint is COLMAP's FeatureKeypoint(x, y, scale, orientation);
// an affine one keeps its whole frame, scale * KeypointFrame, through the 6
// columns and back.
TEST(ColmapDatabase, SimilarityAndAffineKeypointsRoundTripThroughSixColumns) {
  ScopedTempDir dir;
  const std::string path = dir / "db.db";
  Keypoints keypoints = SomeKeypoints(12);
  for (size_t i = 6; i < keypoints.size(); ++i) {  // ellipses of axis ratio up to 4, at any angle
    const double e = 1.0 + 0.2 * static_cast<double>(i - 5), t = 0.9 * static_cast<double>(i);
    const double c = std::cos(t), s = std::sin(t);
    keypoints[i].shape_xx = static_cast<float>(c * c * e + s * s / e);
    keypoints[i].shape_xy = static_cast<float>(c * s * (e - 1 / e));
    keypoints[i].shape_yy = static_cast<float>(s * s * e + c * c / e);
    keypoints[i].orientation = static_cast<float>(1.3 * static_cast<double>(i));  // beyond pi too
  }
  {
    Database db = Database::Create(path);
    db.AddCamera(DefaultSimpleRadialCamera(100, 100));
    db.AddImage("a", 1);
    db.WriteKeypoints(1, keypoints);
  }
  RawConnection raw(path);
  EXPECT_EQ(raw.Int("SELECT cols FROM keypoints"), 6);
  const std::vector<uint8_t> blob = raw.Blob("SELECT data FROM keypoints WHERE image_id = 1");
  ASSERT_EQ(blob.size(), keypoints.size() * 6 * sizeof(float));
  const float* rows = reinterpret_cast<const float*>(blob.data());
  const Keypoints read = Database::Open(path, true).ReadKeypoints(1);
  ASSERT_EQ(read.size(), keypoints.size());
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const Keypoint &kp = keypoints[i], &back = read[i];
    const float* row = rows + 6 * i;
    const PatchFrame f = KeypointFrame(kp);
    EXPECT_EQ(row[2], kp.scale * f.a) << i;
    EXPECT_EQ(row[5], kp.scale * f.d) << i;
    if (!kp.HasAffineShape()) {  // COLMAP's s [cos -sin; sin cos]
      EXPECT_FLOAT_EQ(row[2], kp.scale * std::cos(kp.orientation)) << i;
      EXPECT_FLOAT_EQ(row[3], -kp.scale * std::sin(kp.orientation)) << i;
      EXPECT_FLOAT_EQ(row[4], kp.scale * std::sin(kp.orientation)) << i;
      EXPECT_FLOAT_EQ(row[5], kp.scale * std::cos(kp.orientation)) << i;
    }
    EXPECT_FLOAT_EQ(back.x, kp.x) << i;
    EXPECT_FLOAT_EQ(back.y, kp.y) << i;
    EXPECT_NEAR(back.scale, kp.scale, 1e-5 * kp.scale) << i;
    EXPECT_LT(AngleBetween(back.orientation, kp.orientation), 1e-5) << i;
    EXPECT_EQ(back.HasAffineShape(), kp.HasAffineShape()) << i;
    EXPECT_NEAR(back.shape_xx, kp.shape_xx, 1e-5) << i;
    EXPECT_NEAR(back.shape_xy, kp.shape_xy, 1e-5) << i;
    EXPECT_NEAR(back.shape_yy, kp.shape_yy, 1e-5) << i;
    // The frame itself, which is what COLMAP and the patch sampler see.
    const PatchFrame g = KeypointFrame(back);
    EXPECT_NEAR(back.scale * g.a, row[2], 1e-5 * kp.scale) << i;
    EXPECT_NEAR(back.scale * g.b, row[3], 1e-5 * kp.scale) << i;
    EXPECT_NEAR(back.scale * g.c, row[4], 1e-5 * kp.scale) << i;
    EXPECT_NEAR(back.scale * g.d, row[5], 1e-5 * kp.scale) << i;
  }
}

// Databases written before the 6 columns hold x, y, scale, orientation.
TEST(ColmapDatabase, ReadsFourColumnKeypointsOfOlderGeodesc) {
  ScopedTempDir dir;
  const std::string path = dir / "db.db";
  {
    Database db = Database::Create(path);
    db.AddCamera(DefaultSimpleRadialCamera(100, 100));
    db.AddImage("a", 1);
    db.AddImage("b", 1);
  }
  InsertKeypointRow(path, 1, 2, 4, {10.5f, 20.5f, 2.5f, 4.0f, 1.0f, 2.0f, 1.25f, -0.5f});
  InsertKeypointRow(path, 2, 1, 2, {3.5f, 4.5f});  // COLMAP's bare points
  Database db = Database::Open(path, true);
  const Keypoints k = db.ReadKeypoints(1);
  ASSERT_EQ(k.size(), 2u);
  EXPECT_EQ(k[0].x, 10.0f);
  EXPECT_EQ(k[0].y, 20.0f);
  EXPECT_EQ(k[0].scale, 2.5f);
  EXPECT_EQ(k[0].orientation, 4.0f);  // as stored, not wrapped
  EXPECT_EQ(k[1].scale, 1.25f);
  EXPECT_EQ(k[1].orientation, -0.5f);
  EXPECT_FALSE(k[0].HasAffineShape() || k[1].HasAffineShape());
  const Keypoints bare = db.ReadKeypoints(2);
  ASSERT_EQ(bare.size(), 1u);
  EXPECT_EQ(bare[0].x, 3.0f);
  EXPECT_EQ(bare[0].scale, 1.0f);
}

// A 6-column row without a frame (determinant <= 0, NaN, infinity) is an
// error naming the database and image, not a keypoint of scale NaN.
TEST(ColmapDatabase, BadSixColumnRowIsAOneLineError) {
  ScopedTempDir dir;
  const std::string path = dir / "db.db";
  {
    Database db = Database::Create(path);
    db.AddCamera(DefaultSimpleRadialCamera(100, 100));
    db.AddImage("a", 1);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const std::vector<std::array<float, 6>> bad = {
      {10, 20, 0, 0, 0, 0},     // no frame at all
      {10, 20, 1, 2, 2, 1},     // determinant -3
      {10, 20, -1, 0, 0, 1},    // a mirror
      {10, 20, nan, 0, 0, 1},
      {10, 20, 1, 0, 0, inf},
      {nan, 20, 1, 0, 0, 1},
  };
  for (const std::array<float, 6>& row : bad) {
    std::vector<float> values = {10.5f, 20.5f, 2, 0, 0, 2};  // keypoint 0 is fine
    values.insert(values.end(), row.begin(), row.end());
    InsertKeypointRow(path, 1, 2, 6, values);
    const std::string e = ErrorOf([&] { Database::Open(path, true).ReadKeypoints(1); });
    EXPECT_NE(e.find(path + ": reading keypoints of image 1: keypoint 1 has no valid affine frame"),
              std::string::npos)
        << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  // Nor is a keypoint without a frame written.
  Database db = Database::Open(path);
  Keypoints zero = SomeKeypoints(3);
  zero[2].scale = 0;
  const std::string e = ErrorOf([&] { db.WriteKeypoints(1, zero); });
  EXPECT_NE(e.find(path + ": writing keypoints of image 1: keypoint 2 has no valid frame"), std::string::npos) << e;
}

TEST(ColmapDatabase, BlobSizesAreValidated) {
  ScopedTempDir dir;
  const std::string path = dir / "db.db";
  {
    Database db = Database::Create(path);
    db.AddCamera(DefaultSimpleRadialCamera(100, 100));
    db.AddImage("a", 1);
    db.AddImage("b", 1);
    db.WriteKeypoints(1, SomeKeypoints(4));
    const std::vector<uint8_t> descriptors(4 * 128, 1);
    db.WriteDescriptors(1, descriptors.data(), 4, 128);
    db.WriteMatches(1, 2, {{0, 0}, {1, 1}});
  }
  {
    RawConnection raw(path);
    ASSERT_EQ(raw.Exec("UPDATE keypoints SET rows = 5"), SQLITE_OK);
    ASSERT_EQ(raw.Exec("UPDATE descriptors SET cols = 64"), SQLITE_OK);
    ASSERT_EQ(raw.Exec("UPDATE matches SET rows = 1000000000"), SQLITE_OK);
    ASSERT_EQ(raw.Exec("UPDATE cameras SET params = x'0011'"), SQLITE_OK);
  }
  Database db = Database::Open(path, true);
  std::string error = ErrorOf([&] { db.ReadKeypoints(1); });
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("keypoints of image 1"), std::string::npos) << error;
  EXPECT_NE(error.find("blob has 96 bytes"), std::string::npos) << error;  // 4 keypoints of 6 floats
  error = ErrorOf([&] { db.ReadDescriptors(1); });
  EXPECT_NE(error.find("descriptors of image 1"), std::string::npos) << error;
  error = ErrorOf([&] { db.ReadMatches(2, 1); });
  EXPECT_NE(error.find("matches of images 2 and 1"), std::string::npos) << error;
  error = ErrorOf([&] { db.ReadCameras(); });
  EXPECT_NE(error.find("params blob has 2 bytes"), std::string::npos) << error;
}

TEST(ColmapDatabase, RejectsMissingForeignAndCorruptFiles) {
  ScopedTempDir dir;
  std::string error = ErrorOf([&] { Database::Open(dir / "missing.db"); });
  EXPECT_NE(error.find("missing.db: no such database file"), std::string::npos) << error;

  {
    std::ofstream(dir / "text.db")
        << "this is not a database, just some text that is long enough\n";
  }
  error = ErrorOf([&] { Database::Open(dir / "text.db"); });
  EXPECT_NE(error.find("text.db"), std::string::npos) << error;
  EXPECT_NE(error.find("not an SQLite database"), std::string::npos) << error;

  {
    RawConnection raw(dir / "other.db");
    raw.Exec("CREATE TABLE photos (id INTEGER)");
  }
  error = ErrorOf([&] { Database::Open(dir / "other.db"); });
  EXPECT_NE(error.find("other.db: not a COLMAP database"), std::string::npos) << error;

  // A real database with its pages overwritten by garbage.
  Database::Create(dir / "corrupt.db");
  {
    std::fstream file(dir / "corrupt.db", std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(100);
    const std::string garbage(3000, '\x5a');
    file.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  error = ErrorOf([&] {
    Database db = Database::Open(dir / "corrupt.db");
    db.ReadImages();
  });
  EXPECT_NE(error.find("corrupt.db"), std::string::npos) << error;
  EXPECT_FALSE(error.empty());

  error = ErrorOf([&] { Database::Create(dir.path()); });
  EXPECT_NE(error.find("is a directory"), std::string::npos) << error;
}

TEST(ColmapDatabase, ReportsLockedDatabase) {
  ScopedTempDir dir;
  const std::string path = dir / "db.db";
  Database::Create(path);
  RawConnection other(path);
  ASSERT_EQ(other.Exec("BEGIN EXCLUSIVE"), SQLITE_OK);
  ASSERT_EQ(other.Exec("INSERT INTO cameras(model, width, height, params, prior_focal_length) "
                       "VALUES(0, 10, 10, NULL, 0)"),
            SQLITE_OK);

  Database db = Database::Open(path);
  db.SetBusyTimeout(300);
  const auto start = std::chrono::steady_clock::now();
  const std::string error = ErrorOf([&] { db.AddCamera(DefaultSimpleRadialCamera(100, 100)); });
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_NE(error.find(path + ": adding camera: database is locked"), std::string::npos) << error;
  EXPECT_GE(waited, 0.25);  // it waited for the lock before giving up
  EXPECT_EQ(ErrorOf([&] { db.BeginTransaction(); }).find("database is locked") != std::string::npos,
            true);
  EXPECT_FALSE(db.in_transaction());

  // Once the other writer is done, writing works.
  ASSERT_EQ(other.Exec("COMMIT"), SQLITE_OK);
  EXPECT_EQ(db.AddCamera(DefaultSimpleRadialCamera(100, 100)), 2u);
}

TEST(ColmapDatabase, ReadOnlyAndInvalidWrites) {
  ScopedTempDir dir;
  const std::string path = dir / "db.db";
  {
    Database db = Database::Create(path);
    db.AddCamera(DefaultSimpleRadialCamera(100, 100));
    db.AddImage("a", 1);
    EXPECT_NE(ErrorOf([&] { db.AddImage("a", 1); }).find("UNIQUE"), std::string::npos);
    EXPECT_NE(ErrorOf([&] { db.AddImage("b", 99); }).find("FOREIGN KEY"), std::string::npos);
    EXPECT_NE(ErrorOf([&] { db.WriteMatches(1, 1, {}); }).find("with itself"), std::string::npos);
    Camera bad = DefaultSimpleRadialCamera(100, 100);
    bad.params.pop_back();
    EXPECT_NE(ErrorOf([&] { db.AddCamera(bad); }).find("needs 4 parameters"), std::string::npos);
    bad.model_id = 42;
    EXPECT_NE(ErrorOf([&] { db.AddCamera(bad); }).find("unknown camera model"), std::string::npos);
  }
  Database db = Database::Open(path, true);
  EXPECT_NE(ErrorOf([&] { db.AddImage("b", 1); }).find("read-only"), std::string::npos);
  EXPECT_EQ(db.NumRows(DatabaseTable::kImages), 1);
}

TEST(ColmapDatabase, TransactionRollsBackUnlessCommitted) {
  ScopedTempDir dir;
  Database db = Database::Create(dir / "db.db");
  try {
    Transaction transaction(db);
    db.AddCamera(DefaultSimpleRadialCamera(100, 100));
    throw Error("something failed");
  } catch (const Error&) {
  }
  EXPECT_FALSE(db.in_transaction());
  EXPECT_EQ(db.NumRows(DatabaseTable::kCameras), 0);

  Database moved = std::move(db);
  EXPECT_EQ(moved.AddCamera(DefaultSimpleRadialCamera(100, 100)), 1u);
  EXPECT_NE(ErrorOf([&] { db.NumRows(DatabaseTable::kCameras); }).find("closed"),
            std::string::npos);
  moved.Close();
  EXPECT_NE(ErrorOf([&] { moved.ReadCameras(); }).find("closed"), std::string::npos);
}

}  // namespace
}  // namespace geodesc::colmap
