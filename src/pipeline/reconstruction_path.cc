#include "pipeline/reconstruction_path.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "colmap/colmap_runner.h"
#include "colmap/model_view.h"
#include "colmap/sparse_model.h"
#include "image/image_io.h"
#include "util/atomic_file.h"

#include "util/error.h"

namespace geodesc {
namespace fs = std::filesystem;

void ReconstructionPathOptions::Check() const {
  export_options.matching.Check();
  export_options.verification.Check();
  reconstruction.Check();
}

ReconstructionPathOptions ReconstructionPathDefaults() {
  ReconstructionPathOptions o;
  SiftDetectorOptions& detector = o.export_options.extraction.detector;
  // COLMAP's own DoG peak threshold (0.02 / 3): the reference's 0.0067 / 3
  // fills the budget with faint coarse keypoints.
  detector.contrast_threshold = 0.02;
  // COLMAP keeps whole octaves past its 8,192 (about 12,500 per Strecha
  // image); 16,384 gives the mapper as many candidates.
  detector.max_keypoints = 16384;
  // The ratio is the descriptor's own (DefaultMatchingRatio), set by the caller
  // once the descriptor is known. Every pair passes the pair gate before it is
  // kept (unrelated photos fail it). Guided matching is off: its band collects
  // matches that agree with the gate's F by construction, and on sparse views
  // that F is often wrong (every 3rd photo of entry-P10: a median rotation error
  // of 159 degrees with it, 4.4 without, COLMAP's pipeline 3.9; docs/RECONSTRUCTION.md).
  o.export_options.verification.guided = false;
  // Refinement (point_triangulator + bundle_adjuster) lost points on entry-P10
  // (18,826 against 18,858, reprojection 0.48 against 0.45 px): off.
  o.reconstruction.refine = false;
  // COLMAP's verification at 2 px instead of its 4: the camera-accuracy rule's
  // lowest score (1.451 against 1.495 at 4 px; docs/RECONSTRUCTION.md); the
  // messy folder keeps its two complete models and no pair across scenes.
  o.reconstruction.verification = {{"SiftMatching.max_error", "2"}};
  return o;
}

ReconstructionPathOptions PaperProtocol() {
  ReconstructionPathOptions o;
  o.export_options.verification.gate.enabled = false;  // COLMAP's verification alone
  o.export_options.matching.ratio = 0;  // mutual nearest neighbours only
  return o;
}

namespace {

std::string Joined(const std::vector<std::string>& names, size_t max_names = 12) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < max_names; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > max_names) out += ", ... (" + std::to_string(names.size() - max_names) + " more)";
  return out;
}

// Every sub-model the mapper wrote, most images first (ties: most points).
std::vector<ReconstructedModel> ReadModels(const std::string& sparse_dir) {
  std::vector<ReconstructedModel> models;
  for (const std::string& dir : colmap::ListSubModels(sparse_dir)) {
    ReconstructedModel m;
    m.dir = dir;
    const colmap::SparseModel model = colmap::ReadSparseModel(dir);
    for (const auto& [id, image] : model.images) m.images.push_back(image.name);
    std::sort(m.images.begin(), m.images.end());
    m.statistics = colmap::ComputeStatistics(model);
    models.push_back(std::move(m));
  }
  std::stable_sort(models.begin(), models.end(), [](const ReconstructedModel& a, const ReconstructedModel& b) {
    if (a.images.size() != b.images.size()) return a.images.size() > b.images.size();
    return a.statistics.num_points3D > b.statistics.num_points3D;
  });
  return models;
}

}  // namespace

ReconstructionPathResult RunReconstructionPath(const std::string& image_dir, const std::string& out_dir,
                                               const ReconstructionPathOptions& options, bool overwrite) {
  options.Check();
  std::error_code ec;
  Check(fs::is_directory(image_dir, ec), image_dir + ": no such image directory");
  const size_t num_images = ListImages(image_dir).size();
  Check(num_images >= 2, image_dir + ": need at least 2 images (found " + std::to_string(num_images) + ")");
  const fs::path out(out_dir);
  ReconstructionPathResult r;
  r.database = (out / "database.db").string();
  const fs::path sparse = out / "sparse";
  const fs::path picture = out / "model.png";
  if (overwrite) {
    fs::remove_all(sparse, ec);
    fs::remove(picture, ec);
  } else {
    Check(!fs::exists(r.database, ec), r.database + ": exists already (pass --overwrite to replace it)");
    Check(!fs::exists(sparse, ec), sparse.string() + ": exists already (pass --overwrite to replace it)");
  }
  fs::create_directories(out, ec);
  Check(fs::is_directory(out, ec), out_dir + ": cannot create: " + ec.message());
  r.features = ExportToColmap(r.database, image_dir, options.export_options);

  r.mapper_log = (sparse / "logs" / "mapper.log").string();
  colmap::ReconstructionOptions reconstruction = options.reconstruction;
  reconstruction.keep_small_models = true;
  try {
    r.model = colmap::ReconstructFromDatabase(r.database, r.features.pairs_path, image_dir, sparse.string(),
                                              reconstruction, &r.timings);
  } catch (const Error& e) {
    r.failure = e.what();
  }
  r.graph = colmap::ReadVerifiedPairGraph(r.database);
  if (!r.ok() && r.graph.verified_pairs == 0) r.failure = "no pair of images has verified matches";
  r.models = ReadModels(sparse.string());
  std::set<std::string> registered;
  for (const ReconstructedModel& m : r.models) registered.insert(m.images.begin(), m.images.end());
  for (const std::string& name : r.graph.images)
    if (!registered.count(name)) r.unregistered.push_back(name);
  if (r.ok() && !r.model.model.points3D.empty()) {
    std::vector<uchar> png;
    const std::string title = fs::path(image_dir).filename().string() + ", geodesc reconstruct (largest model)";
    if (cv::imencode(".png", colmap::DrawModelView(r.model.model, 900, title), png)) {
      WriteFileAtomic(picture.string(), png.data(), png.size());
      r.picture = picture.string();
    }
  }
  return r;
}

std::vector<std::string> DescribeReconstructionPath(const ReconstructionPathResult& r) {
  std::vector<std::string> lines;
  const size_t n = r.graph.images.size();
  char buffer[256];
  for (size_t k = 0; k < r.models.size(); ++k) {
    const ReconstructedModel& m = r.models[k];
    std::snprintf(buffer, sizeof(buffer), "model %s: %zu/%zu images, %zu points, mean track length %.2f",
                  m.dir.c_str(), m.images.size(), n, m.statistics.num_points3D, m.statistics.mean_track_length);
    lines.push_back(buffer);
    lines.push_back("  images: " + Joined(m.images));
  }
  if (!r.unregistered.empty())
    lines.push_back("not registered (" + std::to_string(r.unregistered.size()) + "): " + Joined(r.unregistered));
  if (!r.graph.isolated.empty())
    lines.push_back("no verified partner (" + std::to_string(r.graph.isolated.size()) +
                    "; these photos share no view that verifies with any other): " + Joined(r.graph.isolated));
  if (r.ok()) return lines;
  lines.push_back("no model: " + r.failure);
  std::snprintf(buffer, sizeof(buffer), "verified pairs: %zu of %zu tried; connected groups of photos: %zu",
                r.graph.verified_pairs, r.features.pairs_tried, r.graph.parts.size());
  lines.push_back(buffer);
  for (const auto& part : r.graph.parts) lines.push_back("  group of " + std::to_string(part.size()) + ": " + Joined(part));
  lines.push_back("what to try: photos that overlap more (each part of the subject in 3 or more photos, from "
                  "viewpoints less than about 30 degrees apart); more keypoints (--max-keypoints 32768); "
                  "--single-camera if one camera took them all");
  if (!r.mapper_log.empty()) lines.push_back("mapper log: " + r.mapper_log);
  return lines;
}

}  // namespace geodesc
