#include "pipeline/reconstruction_path.h"

#include <filesystem>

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
  // once the descriptor is known; guided matching recovers what it rejects
  // (on entry-P10: 1.56x the points of the ratio test alone).
  o.export_options.verification.guided = true;
  // Refinement (point_triangulator + bundle_adjuster) lost points on entry-P10
  // (18,826 against 18,858, reprojection 0.48 against 0.45 px): off.
  o.reconstruction.refine = false;
  return o;
}

ReconstructionPathOptions PaperProtocol() {
  ReconstructionPathOptions o;
  o.export_options.verification.gate.enabled = false;  // COLMAP's verification alone
  o.export_options.matching.ratio = 0;  // mutual nearest neighbours only
  return o;
}

ReconstructionPathResult RunReconstructionPath(const std::string& image_dir, const std::string& out_dir,
                                               const ReconstructionPathOptions& options, bool overwrite) {
  options.Check();
  std::error_code ec;
  Check(fs::is_directory(image_dir, ec), image_dir + ": no such image directory");
  const fs::path out(out_dir);
  ReconstructionPathResult r;
  r.database = (out / "database.db").string();
  const fs::path sparse = out / "sparse";
  if (overwrite) {
    fs::remove_all(sparse, ec);
  } else {
    Check(!fs::exists(r.database, ec), r.database + ": exists already (pass --overwrite to replace it)");
    Check(!fs::exists(sparse, ec), sparse.string() + ": exists already (pass --overwrite to replace it)");
  }
  fs::create_directories(out, ec);
  Check(fs::is_directory(out, ec), out_dir + ": cannot create: " + ec.message());
  r.features = ExportToColmap(r.database, image_dir, options.export_options);
  r.model = colmap::ReconstructFromDatabase(r.database, r.features.pairs_path, image_dir, sparse.string(),
                                            options.reconstruction, &r.timings);
  return r;
}

}  // namespace geodesc
