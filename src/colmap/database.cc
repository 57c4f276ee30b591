#include "colmap/database.h"

#include <sqlite3.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "features/patch_sampler.h"
#include "util/error.h"

namespace geodesc::colmap {
namespace fs = std::filesystem;

namespace {

// COLMAP 3.8's schema, spelled exactly as database_creator spells it (SQLite
// stores the text, so `.schema` of both files is identical).
const char* const kSchema[] = {
    "CREATE TABLE cameras"
    "   (camera_id            INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,"
    "    model                INTEGER                             NOT NULL,"
    "    width                INTEGER                             NOT NULL,"
    "    height               INTEGER                             NOT NULL,"
    "    params               BLOB,"
    "    prior_focal_length   INTEGER                             NOT NULL)",
    "CREATE TABLE images"
    "   (image_id   INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,"
    "    name       TEXT                                NOT NULL UNIQUE,"
    "    camera_id  INTEGER                             NOT NULL,"
    "    prior_qw   REAL,"
    "    prior_qx   REAL,"
    "    prior_qy   REAL,"
    "    prior_qz   REAL,"
    "    prior_tx   REAL,"
    "    prior_ty   REAL,"
    "    prior_tz   REAL,"
    "CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < 2147483647),"
    "FOREIGN KEY(camera_id) REFERENCES cameras(camera_id))",
    "CREATE UNIQUE INDEX index_name ON images(name)",
    "CREATE TABLE keypoints"
    "   (image_id  INTEGER  PRIMARY KEY  NOT NULL,"
    "    rows      INTEGER               NOT NULL,"
    "    cols      INTEGER               NOT NULL,"
    "    data      BLOB,"
    "FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE)",
    "CREATE TABLE descriptors"
    "   (image_id  INTEGER  PRIMARY KEY  NOT NULL,"
    "    rows      INTEGER               NOT NULL,"
    "    cols      INTEGER               NOT NULL,"
    "    data      BLOB,"
    "FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE)",
    "CREATE TABLE matches"
    "   (pair_id  INTEGER  PRIMARY KEY  NOT NULL,"
    "    rows     INTEGER               NOT NULL,"
    "    cols     INTEGER               NOT NULL,"
    "    data     BLOB)",
    "CREATE TABLE two_view_geometries"
    "   (pair_id  INTEGER  PRIMARY KEY  NOT NULL,"
    "    rows     INTEGER               NOT NULL,"
    "    cols     INTEGER               NOT NULL,"
    "    data     BLOB,"
    "    config   INTEGER               NOT NULL,"
    "    F        BLOB,"
    "    E        BLOB,"
    "    H        BLOB,"
    "    qvec     BLOB,"
    "    tvec     BLOB)",
};

// COLMAP 3.8 stamps its version number here.
constexpr int kUserVersion = 3800;

// Preparing these proves the tables and columns we use exist.
const char* const kSchemaProbes[] = {
    "SELECT camera_id, model, width, height, params, prior_focal_length FROM cameras",
    "SELECT image_id, name, camera_id FROM images",
    "SELECT image_id, rows, cols, data FROM keypoints",
    "SELECT image_id, rows, cols, data FROM descriptors",
    "SELECT pair_id, rows, cols, data FROM matches",
    "SELECT pair_id, rows, cols, data, config, F, E, H, qvec, tvec FROM two_view_geometries",
};

std::string SqliteProblem(sqlite3* db, int rc) {
  const int primary = rc & 0xff;
  if (primary == SQLITE_BUSY || primary == SQLITE_LOCKED) {
    return "database is locked (another process is using it)";
  }
  if (primary == SQLITE_NOTADB) return "not an SQLite database";
  if (primary == SQLITE_CORRUPT)
    return "database file is corrupt (" + std::string(sqlite3_errstr(rc)) + ")";
  if (primary == SQLITE_READONLY)
    return "database is read-only (" + std::string(sqlite3_errmsg(db)) + ")";
  return db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
}

[[noreturn]] void ThrowSqlite(const std::string& path, sqlite3* db, int rc,
                              const std::string& what) {
  throw Error(path + ": " + what + ": " + SqliteProblem(db, rc));
}

// RAII over a prepared statement; every failure throws Error naming the file.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& path, const char* sql, std::string what)
      : db_(db), path_(path), what_(std::move(what)) {
    const int rc = sqlite3_prepare_v2(db_, sql, -1, &stmt_, nullptr);
    if (rc != SQLITE_OK) ThrowSqlite(path_, db_, rc, what_);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void BindInt(int index, int64_t value) { Checked(sqlite3_bind_int64(stmt_, index, value)); }
  void BindNull(int index) { Checked(sqlite3_bind_null(stmt_, index)); }
  void BindText(int index, const std::string& text) {
    Checked(sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()),
                              SQLITE_TRANSIENT));
  }
  void BindBlob(int index, const void* data, size_t bytes) {
    Check(bytes <= static_cast<size_t>(std::numeric_limits<int>::max()),
          path_ + ": " + what_ + ": blob of " + std::to_string(bytes) + " bytes is too large");
    // A zero-length blob, not NULL, so that COLMAP reads back an empty array.
    static const char kEmpty = 0;
    Checked(sqlite3_bind_blob(stmt_, index, bytes ? data : &kEmpty, static_cast<int>(bytes),
                              SQLITE_TRANSIENT));
  }

  // True while there is a row to read.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    ThrowSqlite(path_, db_, rc, what_);
  }
  void Run() {
    while (Step()) {
    }
  }

  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::string Text(int col) const {
    const unsigned char* text = sqlite3_column_text(stmt_, col);
    return text ? std::string(reinterpret_cast<const char*>(text),
                              static_cast<size_t>(sqlite3_column_bytes(stmt_, col)))
                : std::string();
  }
  const void* Blob(int col) const { return sqlite3_column_blob(stmt_, col); }
  size_t BlobBytes(int col) const { return static_cast<size_t>(sqlite3_column_bytes(stmt_, col)); }

  const std::string& what() const { return what_; }

 private:
  void Checked(int rc) {
    if (rc != SQLITE_OK) ThrowSqlite(path_, db_, rc, what_);
  }
  sqlite3* db_;
  const std::string& path_;
  std::string what_;
  sqlite3_stmt* stmt_ = nullptr;
};

// Reads a rows x cols matrix blob of `elem_bytes` elements from columns
// (rows_col, cols_col, data_col), checking the blob size against the shape.
template <typename T>
std::vector<T> ReadMatrixBlob(const Statement& stmt, const std::string& path, int rows_col,
                              int cols_col, int data_col, int64_t* rows_out, int64_t* cols_out) {
  const int64_t rows = stmt.Int(rows_col);
  const int64_t cols = stmt.Int(cols_col);
  const std::string where = path + ": " + stmt.what();
  Check(rows >= 0 && cols >= 0 && rows <= std::numeric_limits<int32_t>::max() &&
            cols <= std::numeric_limits<int32_t>::max(),
        where + ": invalid matrix shape " + std::to_string(rows) + " x " + std::to_string(cols));
  const uint64_t expected = static_cast<uint64_t>(rows) * static_cast<uint64_t>(cols) * sizeof(T);
  const size_t bytes = stmt.BlobBytes(data_col);
  Check(bytes == expected, where + ": blob has " + std::to_string(bytes) + " bytes but " +
                               std::to_string(rows) + " x " + std::to_string(cols) + " x " +
                               std::to_string(sizeof(T)) + " = " + std::to_string(expected) +
                               " were expected");
  std::vector<T> values(static_cast<size_t>(rows * cols));
  if (bytes) std::memcpy(values.data(), stmt.Blob(data_col), bytes);
  *rows_out = rows;
  *cols_out = cols;
  return values;
}

// A fixed-size float64 blob (F, E, H, qvec, tvec); NULL or empty keeps `value`.
template <typename Matrix>
void ReadFixedBlob(const Statement& stmt, const std::string& path, int col, const char* name,
                   Matrix* value) {
  const size_t bytes = stmt.BlobBytes(col);
  if (bytes == 0) return;
  constexpr size_t kExpected =
      sizeof(double) * Matrix::RowsAtCompileTime * Matrix::ColsAtCompileTime;
  Check(bytes == kExpected, path + ": " + stmt.what() + ": " + name + " blob has " +
                                std::to_string(bytes) + " bytes, expected " +
                                std::to_string(kExpected));
  // Stored row-major.
  Eigen::Matrix<double, Matrix::RowsAtCompileTime, Matrix::ColsAtCompileTime,
                Matrix::ColsAtCompileTime == 1 ? Eigen::ColMajor : Eigen::RowMajor>
      row_major;
  std::memcpy(row_major.data(), stmt.Blob(col), bytes);
  *value = row_major;
}

template <typename Matrix>
void BindFixedBlob(Statement& stmt, int index, const Matrix& value) {
  Eigen::Matrix<double, Matrix::RowsAtCompileTime, Matrix::ColsAtCompileTime,
                Matrix::ColsAtCompileTime == 1 ? Eigen::ColMajor : Eigen::RowMajor>
      row_major = value;
  stmt.BindBlob(index, row_major.data(), sizeof(double) * row_major.size());
}

void CheckImageId(const std::string& path, uint32_t image_id) {
  Check(image_id > 0 && image_id < kMaxNumImages,
        path + ": invalid image id " + std::to_string(image_id));
}

void CheckPair(const std::string& path, uint32_t image_id1, uint32_t image_id2) {
  CheckImageId(path, image_id1);
  CheckImageId(path, image_id2);
  Check(image_id1 != image_id2,
        path + ": cannot store matches of image " + std::to_string(image_id1) + " with itself");
}

std::string PairName(uint32_t id1, uint32_t id2) {
  return "images " + std::to_string(id1) + " and " + std::to_string(id2);
}

// Matches are stored for (min id, max id): swap the columns if needed.
std::vector<uint32_t> OrientedMatchBlob(const FeatureMatches& matches, bool swap) {
  std::vector<uint32_t> blob(matches.size() * 2);
  for (size_t i = 0; i < matches.size(); ++i) {
    blob[2 * i] = matches[i][swap ? 1 : 0];
    blob[2 * i + 1] = matches[i][swap ? 0 : 1];
  }
  return blob;
}

FeatureMatches MatchesFromBlob(const std::vector<uint32_t>& blob, bool swap) {
  FeatureMatches matches(blob.size() / 2);
  for (size_t i = 0; i < matches.size(); ++i) {
    matches[i][swap ? 1 : 0] = blob[2 * i];
    matches[i][swap ? 0 : 1] = blob[2 * i + 1];
  }
  return matches;
}

// The geometry seen from the other image (COLMAP's TwoViewGeometry::Invert).
void InvertGeometry(TwoViewGeometry* g) {
  g->F.transposeInPlace();
  g->E.transposeInPlace();
  if (g->H.determinant() != 0) g->H = g->H.inverse().eval();
  const Eigen::Quaterniond q(g->qvec(0), g->qvec(1), g->qvec(2), g->qvec(3));
  if (q.norm() > 0) {
    const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
    g->tvec = -R.transpose() * g->tvec;
  }
  g->qvec = Eigen::Vector4d(g->qvec(0), -g->qvec(1), -g->qvec(2), -g->qvec(3));
}

const char* TableName(DatabaseTable table) {
  switch (table) {
    case DatabaseTable::kCameras:
      return "cameras";
    case DatabaseTable::kImages:
      return "images";
    case DatabaseTable::kKeypoints:
      return "keypoints";
    case DatabaseTable::kDescriptors:
      return "descriptors";
    case DatabaseTable::kMatches:
      return "matches";
    case DatabaseTable::kTwoViewGeometries:
      return "two_view_geometries";
  }
  return "?";
}

sqlite3* OpenConnection(const std::string& path, int flags) {
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string problem = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    sqlite3_close_v2(db);
    throw Error(path + ": cannot open database: " + problem);
  }
  sqlite3_extended_result_codes(db, 1);
  return db;
}

}  // namespace

uint64_t ImagePairToPairId(uint32_t image_id1, uint32_t image_id2) {
  const uint64_t a = std::min(image_id1, image_id2);
  const uint64_t b = std::max(image_id1, image_id2);
  return kMaxNumImages * a + b;
}

std::pair<uint32_t, uint32_t> PairIdToImagePair(uint64_t pair_id) {
  const uint64_t id2 = pair_id % kMaxNumImages;
  const uint64_t id1 = (pair_id - id2) / kMaxNumImages;
  return {static_cast<uint32_t>(id1), static_cast<uint32_t>(id2)};
}

void CheckNotLocked(const std::string& path, int timeout_ms) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return;
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    sqlite3_close_v2(db);
    return;
  }
  sqlite3_busy_timeout(db, std::max(0, timeout_ms));
  const int rc = sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
  if (rc == SQLITE_OK) sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close_v2(db);
  Check((rc & 0xff) != SQLITE_BUSY && (rc & 0xff) != SQLITE_LOCKED,
        path + ": database is locked by another process (is COLMAP using it?)");
}

// ---------------------------------------------------------------------------

Database::Database(sqlite3* db, std::string path, bool read_only)
    : db_(db), path_(std::move(path)), read_only_(read_only) {
  sqlite3_busy_timeout(db_, busy_timeout_ms_);
}

Database Database::Create(const std::string& path) {
  std::error_code ec;
  Check(!fs::is_directory(path, ec), path + ": is a directory, cannot create a database there");
  // Stale WAL or journal files of a previous database would be replayed into
  // the new one.
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    fs::remove(path + suffix, ec);
    Check(!ec, path + suffix + ": cannot remove old file (" + ec.message() + ")");
  }
  Database database(OpenConnection(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE), path, false);
  // The same settings COLMAP uses; WAL lets readers and one writer overlap.
  database.Execute("PRAGMA journal_mode=WAL", "setting journal mode");
  database.Execute("PRAGMA synchronous=NORMAL", "setting synchronous mode");
  database.Execute("PRAGMA foreign_keys=ON", "enabling foreign keys");
  {
    Transaction transaction(database);
    for (const char* sql : kSchema) database.Execute(sql, "creating the COLMAP schema");
    database.Execute("PRAGMA user_version=" + std::to_string(kUserVersion), "setting user_version");
    transaction.Commit();
  }
  return database;
}

Database Database::Open(const std::string& path, bool read_only) {
  std::error_code ec;
  Check(fs::exists(path, ec), path + ": no such database file");
  Check(fs::is_regular_file(path, ec), path + ": is not a regular file");
  const int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  Database database(OpenConnection(path, flags), path, read_only);
  database.CheckSchema();
  if (!read_only) database.Execute("PRAGMA foreign_keys=ON", "enabling foreign keys");
  return database;
}

void Database::CheckSchema() const {
  // The first read of the file: a non-SQLite or corrupt file fails here.
  {
    Statement stmt(handle(), path_, "SELECT name FROM sqlite_master WHERE type='table'",
                   "reading the schema");
    stmt.Run();
  }
  for (const char* probe : kSchemaProbes) {
    sqlite3_stmt* stmt = nullptr;
    const int rc = sqlite3_prepare_v2(db_, probe, -1, &stmt, nullptr);
    const std::string problem = rc == SQLITE_OK ? "" : sqlite3_errmsg(db_);
    sqlite3_finalize(stmt);
    if (rc != SQLITE_OK) {
      if ((rc & 0xff) == SQLITE_BUSY || (rc & 0xff) == SQLITE_LOCKED) {
        ThrowSqlite(path_, db_, rc, "reading the schema");
      }
      throw Error(path_ + ": not a COLMAP database (" + problem + ")");
    }
  }
}

Database::~Database() { CloseNoThrow(); }

Database::Database(Database&& other) noexcept
    : db_(other.db_),
      path_(std::move(other.path_)),
      read_only_(other.read_only_),
      in_transaction_(other.in_transaction_),
      busy_timeout_ms_(other.busy_timeout_ms_) {
  other.db_ = nullptr;
  other.in_transaction_ = false;
}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    CloseNoThrow();
    db_ = other.db_;
    path_ = std::move(other.path_);
    read_only_ = other.read_only_;
    in_transaction_ = other.in_transaction_;
    busy_timeout_ms_ = other.busy_timeout_ms_;
    other.db_ = nullptr;
    other.in_transaction_ = false;
  }
  return *this;
}

void Database::CloseNoThrow() noexcept {
  if (!db_) return;
  if (in_transaction_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  in_transaction_ = false;
  sqlite3_close_v2(db_);
  db_ = nullptr;
}

void Database::Close() {
  Check(!in_transaction_, path_ + ": closing with a transaction still open");
  if (db_) {
    const int rc = sqlite3_close(db_);
    if (rc != SQLITE_OK) ThrowSqlite(path_, db_, rc, "closing");
    db_ = nullptr;
  }
}

sqlite3* Database::handle() const {
  Check(db_ != nullptr, (path_.empty() ? std::string("database") : path_) + ": database is closed");
  return db_;
}

void Database::SetBusyTimeout(int milliseconds) {
  busy_timeout_ms_ = std::max(0, milliseconds);
  sqlite3_busy_timeout(handle(), busy_timeout_ms_);
}

void Database::Execute(const std::string& sql, const std::string& what) const {
  char* message = nullptr;
  const int rc = sqlite3_exec(handle(), sql.c_str(), nullptr, nullptr, &message);
  sqlite3_free(message);
  if (rc != SQLITE_OK) ThrowSqlite(path_, db_, rc, what);
}

void Database::CheckWritable(const std::string& what) const {
  handle();
  Check(!read_only_, path_ + ": " + what + ": database was opened read-only");
}

// --- transactions ----------------------------------------------------------

void Database::BeginTransaction() {
  Check(!in_transaction_, path_ + ": a transaction is already open");
  // IMMEDIATE takes the write lock now, so a locked database fails here and
  // not halfway through a batch.
  Execute(read_only_ ? "BEGIN" : "BEGIN IMMEDIATE", "beginning a transaction");
  in_transaction_ = true;
}

void Database::CommitTransaction() {
  Check(in_transaction_, path_ + ": no transaction to commit");
  Execute("COMMIT", "committing");
  in_transaction_ = false;
}

void Database::RollbackTransaction() {
  Check(in_transaction_, path_ + ": no transaction to roll back");
  in_transaction_ = false;
  Execute("ROLLBACK", "rolling back");
}

Transaction::Transaction(Database& database) : database_(database) {
  database_.BeginTransaction();
  active_ = true;
}

Transaction::~Transaction() {
  if (active_ && database_.in_transaction()) {
    try {
      database_.RollbackTransaction();
    } catch (const Error&) {
      // Nothing sensible to do in a destructor; SQLite rolls back on close.
    }
  }
}

void Transaction::Commit() {
  Check(active_, database_.path() + ": transaction already committed");
  database_.CommitTransaction();
  active_ = false;
}

// --- cameras and images ----------------------------------------------------

uint32_t Database::AddCamera(const Camera& camera) {
  const std::string what = "adding camera";
  CheckWritable(what);
  ValidateCamera(camera, path_ + ": " + what);
  Statement stmt(handle(), path_,
                 "INSERT INTO cameras(camera_id, model, width, height, params, prior_focal_length) "
                 "VALUES(?, ?, ?, ?, ?, ?)",
                 what);
  if (camera.camera_id == 0) {
    stmt.BindNull(1);
  } else {
    stmt.BindInt(1, camera.camera_id);
  }
  stmt.BindInt(2, camera.model_id);
  stmt.BindInt(3, camera.width);
  stmt.BindInt(4, camera.height);
  stmt.BindBlob(5, camera.params.data(), camera.params.size() * sizeof(double));
  stmt.BindInt(6, camera.prior_focal_length ? 1 : 0);
  stmt.Run();
  return static_cast<uint32_t>(sqlite3_last_insert_rowid(db_));
}

uint32_t Database::AddImage(const std::string& name, uint32_t camera_id, uint32_t image_id) {
  const std::string what = "adding image '" + name + "'";
  CheckWritable(what);
  Check(!name.empty(), path_ + ": adding an image with an empty name");
  if (image_id != 0) CheckImageId(path_, image_id);
  Statement stmt(handle(), path_, "INSERT INTO images(image_id, name, camera_id) VALUES(?, ?, ?)",
                 what);
  if (image_id == 0) {
    stmt.BindNull(1);
  } else {
    stmt.BindInt(1, image_id);
  }
  stmt.BindText(2, name);
  stmt.BindInt(3, camera_id);
  stmt.Run();
  return static_cast<uint32_t>(sqlite3_last_insert_rowid(db_));
}

std::vector<Camera> Database::ReadCameras() const {
  Statement stmt(handle(), path_,
                 "SELECT camera_id, model, width, height, params, prior_focal_length FROM cameras "
                 "ORDER BY camera_id",
                 "reading cameras");
  std::vector<Camera> cameras;
  while (stmt.Step()) {
    Camera camera;
    camera.camera_id = static_cast<uint32_t>(stmt.Int(0));
    const int64_t model = stmt.Int(1), width = stmt.Int(2), height = stmt.Int(3);
    const std::string context = path_ + ": camera " + std::to_string(camera.camera_id);
    Check(IsKnownCameraModel(static_cast<int>(model)) && model == static_cast<int>(model),
          context + ": unknown camera model id " + std::to_string(model));
    Check(width > 0 && height > 0 && width <= std::numeric_limits<int>::max() &&
              height <= std::numeric_limits<int>::max(),
          context + ": invalid size " + std::to_string(width) + "x" + std::to_string(height));
    camera.model_id = static_cast<int>(model);
    camera.width = static_cast<int>(width);
    camera.height = static_cast<int>(height);
    const size_t expected =
        sizeof(double) * static_cast<size_t>(CameraModelNumParams(camera.model_id));
    Check(stmt.BlobBytes(4) == expected,
          context + ": params blob has " + std::to_string(stmt.BlobBytes(4)) + " bytes, model " +
              CameraModelName(camera.model_id) + " needs " + std::to_string(expected));
    camera.params.resize(expected / sizeof(double));
    std::memcpy(camera.params.data(), stmt.Blob(4), expected);
    camera.prior_focal_length = stmt.Int(5) != 0;
    cameras.push_back(std::move(camera));
  }
  return cameras;
}

std::vector<DatabaseImage> Database::ReadImages() const {
  Statement stmt(handle(), path_, "SELECT image_id, name, camera_id FROM images ORDER BY image_id",
                 "reading images");
  std::vector<DatabaseImage> images;
  while (stmt.Step()) {
    images.push_back(
        {static_cast<uint32_t>(stmt.Int(0)), stmt.Text(1), static_cast<uint32_t>(stmt.Int(2))});
  }
  return images;
}

std::optional<DatabaseImage> Database::FindImage(const std::string& name) const {
  Statement stmt(handle(), path_, "SELECT image_id, name, camera_id FROM images WHERE name = ?",
                 "looking up image '" + name + "'");
  stmt.BindText(1, name);
  if (!stmt.Step()) return std::nullopt;
  return DatabaseImage{static_cast<uint32_t>(stmt.Int(0)), stmt.Text(1),
                       static_cast<uint32_t>(stmt.Int(2))};
}

// --- keypoints and descriptors ---------------------------------------------

void Database::WriteKeypoints(uint32_t image_id, const Keypoints& keypoints) {
  const std::string what = "writing keypoints of image " + std::to_string(image_id);
  CheckWritable(what);
  CheckImageId(path_, image_id);
  std::vector<float> blob(keypoints.size() * 6);
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const Keypoint& kp = keypoints[i];
    const PatchFrame f = ScaledKeypointFrame(kp);
    float* row = blob.data() + 6 * i;
    // OpenCV puts the first pixel's centre at 0, COLMAP at 0.5.
    row[0] = kp.x + 0.5f;
    row[1] = kp.y + 0.5f;
    // COLMAP's [a11 a12; a21 a22]: the full frame, scale * KeypointFrame
    // (for a circle FeatureKeypoint(x, y, scale, orientation)'s s R(theta)).
    row[2] = f.a;
    row[3] = f.b;
    row[4] = f.c;
    row[5] = f.d;
    // What ReadKeypoints (and COLMAP's scale) could not invert is not written.
    const double det = double{row[2]} * row[5] - double{row[3]} * row[4];
    Check(std::isfinite(row[0]) && std::isfinite(row[1]) && std::isfinite(det) && det > 0,
          path_ + ": " + what + ": keypoint " + std::to_string(i) + " has no valid frame (scale " +
              std::to_string(kp.scale) + ")");
  }
  Statement stmt(handle(), path_,
                 "INSERT OR REPLACE INTO keypoints(image_id, rows, cols, data) VALUES(?, ?, 6, ?)",
                 what);
  stmt.BindInt(1, image_id);
  stmt.BindInt(2, static_cast<int64_t>(keypoints.size()));
  stmt.BindBlob(3, blob.data(), blob.size() * sizeof(float));
  stmt.Run();
}

Keypoints Database::ReadKeypoints(uint32_t image_id) const {
  Statement stmt(handle(), path_, "SELECT rows, cols, data FROM keypoints WHERE image_id = ?",
                 "reading keypoints of image " + std::to_string(image_id));
  stmt.BindInt(1, image_id);
  if (!stmt.Step()) return {};
  int64_t rows = 0, cols = 0;
  const std::vector<float> blob = ReadMatrixBlob<float>(stmt, path_, 0, 1, 2, &rows, &cols);
  Check(rows == 0 || cols == 2 || cols == 4 || cols == 6,
        path_ + ": " + stmt.what() + ": keypoints have " + std::to_string(cols) +
            " columns, expected 2, 4 or 6");
  Keypoints keypoints(static_cast<size_t>(rows));
  for (int64_t i = 0; i < rows; ++i) {
    const float* row = blob.data() + i * cols;
    Keypoint& kp = keypoints[static_cast<size_t>(i)];
    kp.x = row[0] - 0.5f;
    kp.y = row[1] - 0.5f;
    if (cols == 4) {  // older geodesc databases: x, y, scale, orientation
      kp.scale = row[2];
      kp.orientation = row[3];
    } else if (cols == 6) {
      // [a11 a12; a21 a22] = scale * KeypointFrame: its inverse gives back
      // scale, orientation and shape (for COLMAP's own SIFT rows, a circle).
      const double det = double{row[2]} * row[5] - double{row[3]} * row[4];
      Check(std::all_of(row, row + 6, [](float v) { return std::isfinite(v); }) && det > 0,
            path_ + ": " + stmt.what() + ": keypoint " + std::to_string(i) +
                " has no valid affine frame (determinant <= 0 or non-finite values)");
      SetKeypointFrame(PatchFrame{row[2], row[3], row[4], row[5]}, &kp);
    }
  }
  return keypoints;
}

void Database::WriteDescriptors(uint32_t image_id, const uint8_t* data, int rows, int cols) {
  const std::string what = "writing descriptors of image " + std::to_string(image_id);
  CheckWritable(what);
  CheckImageId(path_, image_id);
  Check(rows >= 0 && cols >= 0, path_ + ": " + what + ": negative shape");
  Check(data != nullptr || rows == 0 || cols == 0, path_ + ": " + what + ": no data");
  Statement stmt(
      handle(), path_,
      "INSERT OR REPLACE INTO descriptors(image_id, rows, cols, data) VALUES(?, ?, ?, ?)", what);
  stmt.BindInt(1, image_id);
  stmt.BindInt(2, rows);
  stmt.BindInt(3, cols);
  stmt.BindBlob(4, data, static_cast<size_t>(rows) * static_cast<size_t>(cols));
  stmt.Run();
}

DescriptorMatrix Database::ReadDescriptors(uint32_t image_id) const {
  Statement stmt(handle(), path_, "SELECT rows, cols, data FROM descriptors WHERE image_id = ?",
                 "reading descriptors of image " + std::to_string(image_id));
  stmt.BindInt(1, image_id);
  DescriptorMatrix matrix;
  if (!stmt.Step()) return matrix;
  int64_t rows = 0, cols = 0;
  matrix.data = ReadMatrixBlob<uint8_t>(stmt, path_, 0, 1, 2, &rows, &cols);
  matrix.rows = static_cast<int>(rows);
  matrix.cols = static_cast<int>(cols);
  return matrix;
}

// --- matches and two-view geometries ---------------------------------------

void Database::WriteMatches(uint32_t image_id1, uint32_t image_id2, const FeatureMatches& matches) {
  const std::string what = "writing matches of " + PairName(image_id1, image_id2);
  CheckWritable(what);
  CheckPair(path_, image_id1, image_id2);
  const std::vector<uint32_t> blob = OrientedMatchBlob(matches, image_id1 > image_id2);
  Statement stmt(handle(), path_,
                 "INSERT OR REPLACE INTO matches(pair_id, rows, cols, data) VALUES(?, ?, 2, ?)",
                 what);
  stmt.BindInt(1, static_cast<int64_t>(ImagePairToPairId(image_id1, image_id2)));
  stmt.BindInt(2, static_cast<int64_t>(matches.size()));
  stmt.BindBlob(3, blob.data(), blob.size() * sizeof(uint32_t));
  stmt.Run();
}

FeatureMatches Database::ReadMatches(uint32_t image_id1, uint32_t image_id2) const {
  CheckPair(path_, image_id1, image_id2);
  Statement stmt(handle(), path_, "SELECT rows, cols, data FROM matches WHERE pair_id = ?",
                 "reading matches of " + PairName(image_id1, image_id2));
  stmt.BindInt(1, static_cast<int64_t>(ImagePairToPairId(image_id1, image_id2)));
  if (!stmt.Step()) return {};
  int64_t rows = 0, cols = 0;
  const std::vector<uint32_t> blob = ReadMatrixBlob<uint32_t>(stmt, path_, 0, 1, 2, &rows, &cols);
  Check(rows == 0 || cols == 2, path_ + ": " + stmt.what() + ": matches have " +
                                    std::to_string(cols) + " columns, expected 2");
  return MatchesFromBlob(blob, image_id1 > image_id2);
}

void Database::WriteTwoViewGeometry(uint32_t image_id1, uint32_t image_id2,
                                    const TwoViewGeometry& geometry) {
  const std::string what = "writing two-view geometry of " + PairName(image_id1, image_id2);
  CheckWritable(what);
  CheckPair(path_, image_id1, image_id2);
  const bool swap = image_id1 > image_id2;
  TwoViewGeometry stored = geometry;
  if (swap) InvertGeometry(&stored);
  const std::vector<uint32_t> blob = OrientedMatchBlob(geometry.inlier_matches, swap);
  Statement stmt(
      handle(), path_,
      "INSERT OR REPLACE INTO two_view_geometries(pair_id, rows, cols, data, config, F, E, "
      "H, qvec, tvec) VALUES(?, ?, 2, ?, ?, ?, ?, ?, ?, ?)",
      what);
  stmt.BindInt(1, static_cast<int64_t>(ImagePairToPairId(image_id1, image_id2)));
  stmt.BindInt(2, static_cast<int64_t>(geometry.inlier_matches.size()));
  stmt.BindBlob(3, blob.data(), blob.size() * sizeof(uint32_t));
  stmt.BindInt(4, geometry.config);
  BindFixedBlob(stmt, 5, stored.F);
  BindFixedBlob(stmt, 6, stored.E);
  BindFixedBlob(stmt, 7, stored.H);
  BindFixedBlob(stmt, 8, stored.qvec);
  BindFixedBlob(stmt, 9, stored.tvec);
  stmt.Run();
}

TwoViewGeometry Database::ReadTwoViewGeometry(uint32_t image_id1, uint32_t image_id2) const {
  CheckPair(path_, image_id1, image_id2);
  Statement stmt(handle(), path_,
                 "SELECT rows, cols, data, config, F, E, H, qvec, tvec FROM two_view_geometries "
                 "WHERE pair_id = ?",
                 "reading two-view geometry of " + PairName(image_id1, image_id2));
  stmt.BindInt(1, static_cast<int64_t>(ImagePairToPairId(image_id1, image_id2)));
  TwoViewGeometry geometry;
  if (!stmt.Step()) return geometry;
  int64_t rows = 0, cols = 0;
  const std::vector<uint32_t> blob = ReadMatrixBlob<uint32_t>(stmt, path_, 0, 1, 2, &rows, &cols);
  Check(rows == 0 || cols == 2, path_ + ": " + stmt.what() + ": matches have " +
                                    std::to_string(cols) + " columns, expected 2");
  const bool swap = image_id1 > image_id2;
  geometry.inlier_matches = MatchesFromBlob(blob, swap);
  geometry.config = static_cast<int>(stmt.Int(3));
  ReadFixedBlob(stmt, path_, 4, "F", &geometry.F);
  ReadFixedBlob(stmt, path_, 5, "E", &geometry.E);
  ReadFixedBlob(stmt, path_, 6, "H", &geometry.H);
  ReadFixedBlob(stmt, path_, 7, "qvec", &geometry.qvec);
  ReadFixedBlob(stmt, path_, 8, "tvec", &geometry.tvec);
  if (swap) InvertGeometry(&geometry);
  return geometry;
}

std::vector<ImagePairInfo> Database::ListMatchedPairs() const {
  Statement stmt(handle(), path_, "SELECT pair_id, rows FROM matches ORDER BY pair_id",
                 "listing matched pairs");
  std::vector<ImagePairInfo> pairs;
  while (stmt.Step()) {
    const auto [id1, id2] = PairIdToImagePair(static_cast<uint64_t>(stmt.Int(0)));
    pairs.push_back({id1, id2, static_cast<int>(stmt.Int(1)), kUndefined});
  }
  return pairs;
}

std::vector<ImagePairInfo> Database::ListTwoViewGeometries() const {
  Statement stmt(handle(), path_,
                 "SELECT pair_id, rows, config FROM two_view_geometries ORDER BY pair_id",
                 "listing two-view geometries");
  std::vector<ImagePairInfo> pairs;
  while (stmt.Step()) {
    const auto [id1, id2] = PairIdToImagePair(static_cast<uint64_t>(stmt.Int(0)));
    pairs.push_back({id1, id2, static_cast<int>(stmt.Int(1)), static_cast<int>(stmt.Int(2))});
  }
  return pairs;
}

int64_t Database::NumRows(DatabaseTable table) const {
  const std::string sql = std::string("SELECT COUNT(*) FROM ") + TableName(table);
  Statement stmt(handle(), path_, sql.c_str(), std::string("counting ") + TableName(table));
  return stmt.Step() ? stmt.Int(0) : 0;
}

int64_t Database::NumKeypoints() const {
  Statement stmt(handle(), path_, "SELECT COALESCE(SUM(rows), 0) FROM keypoints", "counting keypoints");
  return stmt.Step() ? stmt.Int(0) : 0;
}

int64_t Database::NumVerifiedImagePairs() const {
  Statement stmt(handle(), path_, "SELECT COUNT(*) FROM two_view_geometries WHERE rows > 0",
                 "counting verified pairs");
  return stmt.Step() ? stmt.Int(0) : 0;
}

}  // namespace geodesc::colmap
