// Reading and writing COLMAP 3.8 feature databases (SQLite): cameras, images,
// keypoints, descriptors, raw matches and verified two-view geometries.
// The schema is byte-for-byte the one `colmap database_creator` writes, so
// COLMAP's matches_importer and mapper accept our databases and we can read
// theirs. Not thread-safe: use one Database per thread.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "colmap/camera.h"
#include "features/keypoint.h"

struct sqlite3;

namespace geodesc::colmap {

// COLMAP's image ids are below this (it is also the pair-id multiplier).
constexpr uint64_t kMaxNumImages = 2147483647;

// pair_id = 2147483647 * min(id1, id2) + max(id1, id2), as COLMAP keys pairs.
uint64_t ImagePairToPairId(uint32_t image_id1, uint32_t image_id2);
// The inverse; the first id is the smaller.
std::pair<uint32_t, uint32_t> PairIdToImagePair(uint64_t pair_id);

// (index of the keypoint in the first image, index in the second), zero-based.
using FeatureMatch = std::array<uint32_t, 2>;
using FeatureMatches = std::vector<FeatureMatch>;

struct DatabaseImage {
  uint32_t image_id = 0;
  std::string name;  // relative to the image directory given to COLMAP
  uint32_t camera_id = 0;
};

// A rows x cols uint8 matrix, row-major (one descriptor per row).
struct DescriptorMatrix {
  int rows = 0;
  int cols = 0;
  std::vector<uint8_t> data;
};

// two_view_geometries.config values (COLMAP's TwoViewGeometry::ConfigurationType).
enum TwoViewConfig : int {
  kUndefined = 0,
  kDegenerate = 1,
  kCalibrated = 2,
  kUncalibrated = 3,
  kPlanar = 4,
  kPanoramic = 5,
  kPlanarOrPanoramic = 6,
  kWatermark = 7,
  kMultiple = 8,
};

// The verified geometry of an image pair, oriented from the first image of
// the request to the second.
struct TwoViewGeometry {
  int config = kUndefined;
  FeatureMatches inlier_matches;
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::Vector4d qvec = Eigen::Vector4d(1, 0, 0, 0);  // w, x, y, z
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();
};

// One row of the matches or two_view_geometries table; image_id1 < image_id2.
struct ImagePairInfo {
  uint32_t image_id1 = 0;
  uint32_t image_id2 = 0;
  int num_matches = 0;      // rows of the blob (inliers for two-view geometries)
  int config = kUndefined;  // two-view geometries only
};

enum class DatabaseTable {
  kCameras,
  kImages,
  kKeypoints,
  kDescriptors,
  kMatches,
  kTwoViewGeometries
};

// Throws Error naming `path` if another connection holds a write lock on the
// SQLite database there, after waiting up to `timeout_ms` for it. A missing
// file, or one that is not an SQLite database, is not locked.
void CheckNotLocked(const std::string& path, int timeout_ms);

class Database {
 public:
  // Creates a new, empty database at `path`, replacing any file there.
  static Database Create(const std::string& path);
  // Opens an existing COLMAP database; throws Error if it is missing, not an
  // SQLite file, corrupt, or lacks COLMAP's tables.
  static Database Open(const std::string& path, bool read_only = false);

  ~Database();
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  const std::string& path() const { return path_; }
  bool read_only() const { return read_only_; }
  // How long a statement waits for another process's lock before failing
  // with "database is locked" (default 5000 ms).
  void SetBusyTimeout(int milliseconds);
  // Closes now (also done by the destructor); further calls throw.
  void Close();

  // Returns the new camera's id (camera.camera_id if non-zero, else assigned).
  uint32_t AddCamera(const Camera& camera);
  // Returns the new image's id (image_id if non-zero, else assigned).
  uint32_t AddImage(const std::string& name, uint32_t camera_id, uint32_t image_id = 0);
  std::vector<Camera> ReadCameras() const;        // by camera id
  std::vector<DatabaseImage> ReadImages() const;  // by image id
  std::optional<DatabaseImage> FindImage(const std::string& name) const;

  // Keypoints use OpenCV's pixel convention (centre of the first pixel at
  // (0, 0)); the database stores COLMAP's (+0.5), as COLMAP's 6 float32
  // columns x, y, a11, a12, a21, a22, where [[a11, a12], [a21, a22]] is
  // kp.scale * KeypointFrame(kp) (features/patch_sampler.h): the affine shape
  // survives, and a circle is COLMAP's FeatureKeypoint(x, y, scale,
  // orientation). Writing replaces any previous keypoints; a keypoint without
  // a frame of positive determinant (scale 0) is an Error.
  void WriteKeypoints(uint32_t image_id, const Keypoints& keypoints);
  // Reads 6 columns back through SetKeypointFrame (scale, orientation and
  // shape; a row of determinant <= 0 or non-finite values is an Error naming
  // the database and image), 4 columns x, y, scale, orientation (older
  // geodesc databases) and COLMAP's 2 (x, y). An image without a keypoints
  // row gives an empty list.
  Keypoints ReadKeypoints(uint32_t image_id) const;

  void WriteDescriptors(uint32_t image_id, const uint8_t* data, int rows, int cols);
  DescriptorMatrix ReadDescriptors(uint32_t image_id) const;

  // Raw (unverified) matches of keypoint indices image_id1 -> image_id2.
  void WriteMatches(uint32_t image_id1, uint32_t image_id2, const FeatureMatches& matches);
  FeatureMatches ReadMatches(uint32_t image_id1, uint32_t image_id2) const;

  // Mostly for tests: COLMAP's matches_importer writes these.
  void WriteTwoViewGeometry(uint32_t image_id1, uint32_t image_id2,
                            const TwoViewGeometry& geometry);
  // An unverified pair gives config kUndefined and no matches.
  TwoViewGeometry ReadTwoViewGeometry(uint32_t image_id1, uint32_t image_id2) const;

  std::vector<ImagePairInfo> ListMatchedPairs() const;
  std::vector<ImagePairInfo> ListTwoViewGeometries() const;

  int64_t NumRows(DatabaseTable table) const;
  // Keypoints of all images together (their rows, without reading the blobs).
  int64_t NumKeypoints() const;
  // Pairs whose two-view geometry has at least one inlier match.
  int64_t NumVerifiedImagePairs() const;

  // Batch many writes into one transaction (much faster); see Transaction.
  void BeginTransaction();
  void CommitTransaction();
  void RollbackTransaction();
  bool in_transaction() const { return in_transaction_; }

 private:
  Database(sqlite3* db, std::string path, bool read_only);
  void Execute(const std::string& sql, const std::string& what) const;
  void CheckWritable(const std::string& what) const;
  void CheckSchema() const;
  sqlite3* handle() const;
  void CloseNoThrow() noexcept;

  sqlite3* db_ = nullptr;
  std::string path_;
  bool read_only_ = false;
  bool in_transaction_ = false;
  int busy_timeout_ms_ = 5000;
};

// Commits on Commit(); rolls back if destroyed before that (e.g. on an exception).
class Transaction {
 public:
  explicit Transaction(Database& database);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void Commit();

 private:
  Database& database_;
  bool active_ = false;
};

}  // namespace geodesc::colmap
