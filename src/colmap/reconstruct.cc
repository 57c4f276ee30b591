#include "colmap/reconstruct.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "colmap/colmap_runner.h"
#include "colmap/pair_graph.h"
#include "util/error.h"
#include "util/timer.h"

namespace geodesc::colmap {
namespace fs = std::filesystem;

namespace {

bool IsOptionName(const std::string& name) {
  const size_t dot = name.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == name.size()) return false;
  return std::all_of(name.begin(), name.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.'; });
}

}  // namespace

void CheckColmapOptions(const ColmapOptionList& options, const std::string& section) {
  for (const auto& [name, value] : options) {
    geodesc::Check(IsOptionName(name), "COLMAP option '" + name + "': expected Section.name");
    geodesc::Check(name.rfind(section + ".", 0) == 0,
                   "COLMAP option '" + name + "': expected a " + section + ".* option here");
    geodesc::Check(!value.empty() && value.find_first_of(" \t\r\n") == std::string::npos,
                   "COLMAP option '" + name + "': empty value or whitespace in '" + value + "'");
  }
}

std::pair<std::string, std::string> ParseColmapOption(const std::string& text) {
  const size_t eq = text.find('=');
  Check(eq != std::string::npos && eq > 0 && eq + 1 < text.size(),
        "COLMAP option '" + text + "': expected Section.name=value");
  std::pair<std::string, std::string> option(text.substr(0, eq), text.substr(eq + 1));
  Check(IsOptionName(option.first), "COLMAP option '" + text + "': expected Section.name=value");
  return option;
}

void ReconstructionOptions::Check() const {
  CheckColmapOptions(verification, "SiftMatching");
  CheckColmapOptions(mapper, "Mapper");
}

ColmapOptionList MergedColmapOptions(const ColmapOptionList& defaults, const ColmapOptionList& given) {
  ColmapOptionList merged = defaults;
  for (const auto& option : given) {
    auto same = std::find_if(merged.begin(), merged.end(), [&](const auto& o) { return o.first == option.first; });
    if (same != merged.end())
      same->second = option.second;
    else
      merged.push_back(option);
  }
  return merged;
}

std::vector<std::string> ColmapArgs(const ColmapOptionList& options) {
  std::vector<std::string> args;
  for (const auto& [name, value] : options) {
    args.push_back("--" + name);
    args.push_back(value);
  }
  return args;
}

LargestModel ReconstructFromDatabase(const std::string& database, const std::string& pairs_path,
                                     const std::string& image_dir, const std::string& out_dir,
                                     const ReconstructionOptions& options, ReconstructionTimings* timings) {
  options.Check();
  ReconstructionTimings t;
  ColmapRunner runner((fs::path(out_dir) / "logs").string());
  Timer timer;
  if (!pairs_path.empty()) runner.MatchesImporter(database, pairs_path, ColmapArgs(options.verification));
  t.verification = timer.Seconds();
  ColmapOptionList mapper = options.mapper;
  const bool given = std::any_of(mapper.begin(), mapper.end(),
                                 [](const auto& o) { return o.first == "Mapper.min_model_size"; });
  if (options.keep_small_models && !given) {
    t.min_model_size = MinModelSizeFor(ReadVerifiedPairGraph(database));
    if (t.min_model_size > 0) mapper.emplace_back("Mapper.min_model_size", std::to_string(t.min_model_size));
  }
  if (timings) *timings = t;  // also when the mapper fails
  timer.Restart();
  std::vector<std::string> models = runner.Mapper(database, image_dir, out_dir, ColmapArgs(mapper));
  t.mapping = timer.Seconds();
  Check(!models.empty(), "colmap mapper reconstructed nothing (see " + runner.log_dir() + "/mapper.log)");
  LargestModel largest = FindLargestModel(models);
  if (options.refine) {
    timer.Restart();
    const std::string refined = (fs::path(out_dir) / "refined").string();
    std::error_code ec;
    fs::remove_all(refined, ec);  // an earlier refinement of another mapping
    fs::create_directories(refined, ec);
    Check(fs::is_directory(refined, ec), refined + ": cannot create");
    // The Mapper.* options steer point_triangulator's triangulation too.
    std::vector<std::string> args = {"--log_to_stderr", "1", "--database_path", database, "--image_path", image_dir, "--input_path",
                                     largest.dir, "--output_path", refined};
    for (const std::string& a : ColmapArgs(mapper)) args.push_back(a);
    runner.Run("point_triangulator", args);
    runner.Run("bundle_adjuster", {"--log_to_stderr", "1", "--input_path", refined, "--output_path", refined});
    largest = FindLargestModel({refined});
    t.refinement = timer.Seconds();
  }
  if (timings) *timings = t;
  return largest;
}

std::string DescribeReconstruction(const LargestModel& model, size_t images) {
  const ModelStatistics& s = model.statistics;
  char figures[160];
  std::snprintf(figures, sizeof(figures), "mean track length %.2f, mean reprojection error %.2f px",
                s.mean_track_length, s.mean_reprojection_error);
  std::ostringstream out;
  out << "reconstruction " << model.dir << ": " << s.num_registered_images << "/" << images
      << " images registered, " << s.num_points3D << " points, " << s.num_observations << " observations, "
      << figures;
  return out.str();
}

}  // namespace geodesc::colmap
