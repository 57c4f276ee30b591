#include "colmap/reconstruct.h"

#include <filesystem>
#include <sstream>

#include "colmap/colmap_runner.h"
#include "util/error.h"

namespace geodesc::colmap {

LargestModel ReconstructFromDatabase(const std::string& database, const std::string& pairs_path,
                                     const std::string& image_dir, const std::string& out_dir) {
  ColmapRunner runner((std::filesystem::path(out_dir) / "logs").string());
  runner.MatchesImporter(database, pairs_path);
  std::vector<std::string> models = runner.Mapper(database, image_dir, out_dir);
  Check(!models.empty(), "colmap mapper reconstructed nothing (see " + runner.log_dir() + "/mapper.log)");
  return FindLargestModel(models);
}

std::string DescribeReconstruction(const LargestModel& model, size_t images) {
  const ModelStatistics& s = model.statistics;
  std::ostringstream out;
  out << "reconstruction " << model.dir << ": " << s.num_registered_images << "/" << images
      << " images registered, " << s.num_points3D << " points, " << s.num_observations
      << " observations, mean track length " << s.mean_track_length << ", mean reprojection error "
      << s.mean_reprojection_error << " px";
  return out.str();
}

}  // namespace geodesc::colmap
