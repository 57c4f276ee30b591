#include "pipeline/colmap_export.h"

#include <cmath>
#include <filesystem>
#include <memory>

#include "colmap/colmap_runner.h"
#include "colmap/database.h"
#include "describe/quantize.h"
#include "features/hloc_feature_file.h"
#include "image/image_io.h"
#include "matching/hloc_match_file.h"
#include "pipeline/image_pairs.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/timer.h"

namespace geodesc {
namespace fs = std::filesystem;

namespace {

std::string PairsPathFor(const std::string& database_path) { return database_path + ".pairs.txt"; }

// `message` with the temporary file's name replaced by the user's path.
std::string WithUserPath(std::string message, const std::string& temp, const std::string& path) {
  for (size_t at = 0; (at = message.find(temp, at)) != std::string::npos; at += path.size())
    message.replace(at, temp.size(), path);
  return message;
}

}  // namespace

std::vector<uint8_t> DatabaseDescriptors(const FeatureSet& features) {
  if (features.quantized() && IsLearned(features.kind))
    return std::vector<uint8_t>(features.descriptors.datastart, features.descriptors.dataend);
  cv::Mat f = FloatDescriptors(features);
  if (IsLearned(features.kind)) {
    cv::Mat q = QuantizeDescriptors(f);
    return std::vector<uint8_t>(q.datastart, q.dataend);
  }
  std::vector<uint8_t> out(static_cast<size_t>(f.rows) * f.cols);
  for (int i = 0; i < f.rows; ++i)
    for (int j = 0; j < f.cols; ++j)
      out[static_cast<size_t>(i) * f.cols + j] =
          static_cast<uint8_t>(std::min(255.0f, std::max(0.0f, std::round(512.0f * f.at<float>(i, j)))));
  return out;
}

void CheckColmapDatabaseOutputs(const std::string& database_path, const std::vector<std::string>& images) {
  const std::string pairs_path = PairsPathFor(database_path);
  CheckCanWrite(database_path);
  CheckCanWrite(pairs_path);
  for (const std::string& name : images) colmap::CheckPairName(name, pairs_path);
  // Replacing a database another process is writing would lose its work (and
  // its -wal file would be replayed into ours).
  colmap::CheckNotLocked(database_path, 2000);
}

std::string WriteColmapDatabase(const std::string& database_path, const std::vector<std::string>& images,
                                const std::function<FeatureSet(size_t)>& features_of,
                                const std::vector<IndexedPairMatches>& matched, bool single_camera) {
  CheckColmapDatabaseOutputs(database_path, images);
  // Write everything into a temporary database, then rename it into place.
  const std::string temp = TempPathFor(database_path);
  const std::string pairs_path = PairsPathFor(database_path);
  bool pairs_written = false;
  auto discard = [&] {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::remove((temp + suffix).c_str());
    // A pairs list without its database would mislead matches_importer.
    if (pairs_written) std::remove(pairs_path.c_str());
  };
  try {
    colmap::Database db = colmap::Database::Create(temp);
    colmap::Transaction transaction(db);
    uint32_t shared_camera = 0;
    int shared_width = 0, shared_height = 0;
    for (size_t i = 0; i < images.size(); ++i) {
      const FeatureSet f = features_of(i);
      uint32_t camera_id = shared_camera;
      if (!single_camera || shared_camera == 0) {
        camera_id = db.AddCamera(colmap::DefaultSimpleRadialCamera(f.image_width, f.image_height));
        if (single_camera) {
          shared_camera = camera_id;
          shared_width = f.image_width;
          shared_height = f.image_height;
        }
      } else {
        Check(f.image_width == shared_width && f.image_height == shared_height,
              images[i] + ": --single-camera needs images of one size");
      }
      uint32_t image_id = db.AddImage(images[i], camera_id, static_cast<uint32_t>(i + 1));
      db.WriteKeypoints(image_id, f.keypoints);
      std::vector<uint8_t> d = DatabaseDescriptors(f);
      db.WriteDescriptors(image_id, d.data(), static_cast<int>(f.size()), 128);
    }
    for (const IndexedPairMatches& p : matched) {
      colmap::FeatureMatches fm;
      fm.reserve(p.matches.size());
      for (const Match& x : p.matches) fm.push_back({x.a, x.b});
      db.WriteMatches(static_cast<uint32_t>(p.i + 1), static_cast<uint32_t>(p.j + 1), fm);
    }
    transaction.Commit();
    db.Close();
    std::vector<std::pair<std::string, std::string>> names;
    names.reserve(matched.size());
    for (const IndexedPairMatches& p : matched) names.emplace_back(images[p.i], images[p.j]);
    colmap::WritePairsFile(pairs_path, names);
    pairs_written = true;
    colmap::CheckNotLocked(database_path, 2000);
    // A closed database leaves no -wal/-shm; any still there belong to a
    // writer that died and must not be applied to the new file.
    std::error_code ec;
    for (const char* suffix : {"-wal", "-shm", "-journal"}) fs::remove(database_path + suffix, ec);
    CommitTempFile(temp, database_path);
  } catch (const Error& e) {
    discard();
    throw Error(WithUserPath(e.what(), temp, database_path));
  } catch (...) {
    discard();
    throw;
  }
  return pairs_path;
}

ColmapExportResult ExportToColmap(const std::string& database_path, const std::string& image_dir,
                                  const ColmapExportOptions& options) {
  options.matching.Check();
  ColmapExportResult result;
  std::vector<std::string> paths = ListImages(image_dir);
  for (const std::string& p : paths) result.images.push_back(fs::path(p).filename().string());
  // Every output is checked now, not after the extraction.
  CheckColmapDatabaseOutputs(database_path, result.images);
  for (const std::string& hloc : {options.hloc_features, options.hloc_matches})
    if (!hloc.empty()) CheckCanWrite(hloc);

  Timer timer;
  FeatureExtractor extractor(options.extraction);
  if (const DescriptorNetwork* network = extractor.network()) {
    result.model_id = network->model().id;
    result.model_name = network->model().name();
  }
  for (size_t i = 0; i < paths.size(); ++i) {
    result.features.push_back(extractor.Extract(LoadGrayImage(paths[i], 16, options.extraction.max_image_pixels)));
    result.keypoints += result.features.back().size();
    if (options.extract_progress) options.extract_progress(i + 1, paths.size());
  }
  result.extract_seconds = timer.Seconds();

  timer.Restart();
  std::vector<std::pair<int, int>> pairs = SelectImagePairs(result.images, options.pairs);
  std::vector<cv::Mat> descriptors;
  for (const FeatureSet& f : result.features) descriptors.push_back(FloatDescriptors(f));
  std::vector<IndexedPairMatches> matched;
  const PairVerificationOptions verification = WithMatchingOf(options.verification, options.matching);
  for (size_t k = 0; k < pairs.size(); ++k) {
    auto [i, j] = pairs[k];
    std::vector<Match> m = MatchDescriptors(descriptors[i], descriptors[j], options.matching);
    const bool had_matches = static_cast<int>(m.size()) >= options.min_matches;
    m = VerifiedPairMatches(descriptors[i], descriptors[j], result.features[i].keypoints,
                            result.features[j].keypoints, std::move(m), verification);
    if (had_matches && m.empty()) ++result.pairs_gated_out;
    if (static_cast<int>(m.size()) >= options.min_matches) {
      result.matches += m.size();
      matched.push_back({i, j, std::move(m)});
    }
    if (options.match_progress) options.match_progress(k + 1, pairs.size());
  }
  result.pairs_tried = pairs.size();
  result.pairs_written = matched.size();
  result.match_seconds = timer.Seconds();

  // The hloc files are filled first and committed after the database.
  std::unique_ptr<HlocFeatureWriter> hloc_features;
  std::unique_ptr<HlocMatchWriter> hloc_matches;
  if (!options.hloc_features.empty()) {
    hloc_features = std::make_unique<HlocFeatureWriter>(options.hloc_features);
    for (size_t i = 0; i < result.images.size(); ++i) hloc_features->Add(result.images[i], result.features[i]);
  }
  if (!options.hloc_matches.empty()) {
    hloc_matches = std::make_unique<HlocMatchWriter>(options.hloc_matches);
    for (const IndexedPairMatches& p : matched)
      hloc_matches->Add(result.images[p.i], result.images[p.j], result.features[p.i].size(), p.matches);
  }

  result.pairs_path = WriteColmapDatabase(
      database_path, result.images, [&](size_t i) { return result.features[i]; }, matched, options.single_camera);
  if (hloc_features) hloc_features->Commit();
  if (hloc_matches) hloc_matches->Commit();
  return result;
}

}  // namespace geodesc
