#include "colmap/colmap_runner.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "colmap/database.h"
#include "colmap/subprocess.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc::colmap {
namespace fs = std::filesystem;

namespace {

// Options every colmap subcommand we call accepts: log to stderr (captured
// in our log) rather than glog files in /tmp.
const ColmapRunner::Args kCommonArgs = {"--log_to_stderr", "1"};

ColmapRunner::Args Concat(ColmapRunner::Args args, const ColmapRunner::Args& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

bool IsSubModelName(const std::string& name) {
  return !name.empty() && name.size() < 10 &&
         std::all_of(name.begin(), name.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

void CheckPairName(const std::string& name, const std::string& path) {
  Check(!name.empty(), path + ": empty image name in pair list");
  Check(name.find_first_of(" \t\r\n") == std::string::npos,
        path + ": image name '" + name +
            "' contains whitespace, which COLMAP's pair list cannot hold");
}

std::string FindColmapOrEmpty() { return FindExecutable("colmap"); }

std::string FindColmap() {
  std::string path = FindColmapOrEmpty();
  Check(!path.empty(),
        "colmap: executable not found on PATH (install COLMAP 3.8, e.g. apt install colmap)");
  return path;
}

void WritePairsFile(const std::string& path,
                    const std::vector<std::pair<std::string, std::string>>& pairs) {
  std::ostringstream out;
  for (const auto& [a, b] : pairs) {
    CheckPairName(a, path);
    CheckPairName(b, path);
    if (a == b) throw Error(path + ": image '" + a + "' paired with itself");  // message built only on failure
    out << a << " " << b << "\n";
  }
  WriteFileAtomic(path, out.str());
}

void WriteMatchedPairsFile(const Database& database, const std::string& path) {
  std::vector<std::pair<std::string, std::string>> pairs;
  std::vector<DatabaseImage> images = database.ReadImages();
  auto name_of = [&](uint32_t id) -> const std::string& {
    const auto it =
        std::lower_bound(images.begin(), images.end(), id,
                         [](const DatabaseImage& image, uint32_t v) { return image.image_id < v; });
    Check(it != images.end() && it->image_id == id,
          database.path() + ": matches refer to missing image " + std::to_string(id));
    return it->name;
  };
  for (const ImagePairInfo& pair : database.ListMatchedPairs()) {
    pairs.emplace_back(name_of(pair.image_id1), name_of(pair.image_id2));
  }
  WritePairsFile(path, pairs);
}

void CheckMapperOutputDirectory(const std::string& output_dir) {
  std::error_code ec;
  Check(!fs::exists(output_dir, ec) || fs::is_directory(output_dir, ec),
        output_dir + ": exists and is not a directory");
  // Stale sub-models would be indistinguishable from this run's.
  Check(ListSubModels(output_dir).empty(),
        output_dir + ": already holds mapper sub-models; remove them or use another directory");
}

std::vector<std::string> ListSubModels(const std::string& output_dir) {
  std::vector<std::pair<long, std::string>> found;
  std::error_code ec;
  if (!fs::is_directory(output_dir, ec)) return {};
  for (const fs::directory_entry& entry : fs::directory_iterator(output_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory(ec) || !IsSubModelName(name)) continue;
    if (!fs::exists(entry.path() / "cameras.bin", ec) &&
        !fs::exists(entry.path() / "cameras.txt", ec)) {
      continue;
    }
    found.emplace_back(std::stol(name), entry.path().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> dirs;
  dirs.reserve(found.size());
  for (auto& [number, dir] : found) dirs.push_back(std::move(dir));
  return dirs;
}

ColmapRunner::ColmapRunner(std::string log_dir, const std::string& binary)
    : log_dir_(std::move(log_dir)),
      binary_(binary.empty() ? FindColmap() : FindExecutable(binary)) {
  // A bare name is resolved on PATH: the process is started by path.
  Check(!binary_.empty(), binary + ": colmap executable not found or not executable");
  std::error_code ec;
  fs::create_directories(log_dir_, ec);
  Check(fs::is_directory(log_dir_, ec), log_dir_ + ": cannot create log directory");
}

std::string ColmapRunner::Run(const std::string& subcommand, const Args& args) {
  Check(!subcommand.empty() && subcommand.find('/') == std::string::npos,
        "colmap: invalid subcommand '" + subcommand + "'");
  std::string log_path = (fs::path(log_dir_) / (subcommand + ".log")).string();
  std::vector<std::string> argv = {binary_, subcommand};
  argv.insert(argv.end(), args.begin(), args.end());
  ProcessOptions options;
  // No display on servers: Qt must not try to open one.
  options.environment = {{"QT_QPA_PLATFORM", "offscreen"}};
  options.timeout_seconds = timeout_seconds_;
  const ProcessStatus status = RunProcess(argv, log_path, options);
  Check(status.ok(),
        "colmap " + subcommand + " failed (" + status.Describe() + "), see " + log_path);
  return log_path;
}

void ColmapRunner::MatchesImporter(const std::string& database, const std::string& pairs_path,
                                   const Args& extra) {
  Check(fs::is_regular_file(database), database + ": no such database file");
  Check(fs::is_regular_file(pairs_path), pairs_path + ": no such pairs file");
  Run("matches_importer",
      Concat(Concat(kCommonArgs, {"--database_path", database, "--match_list_path", pairs_path,
                                  "--match_type", "pairs", "--SiftMatching.use_gpu", "0"}),
             extra));
}

std::vector<std::string> ColmapRunner::Mapper(const std::string& database,
                                              const std::string& image_dir,
                                              const std::string& output_dir, const Args& extra) {
  Check(fs::is_regular_file(database), database + ": no such database file");
  Check(fs::is_directory(image_dir), image_dir + ": no such image directory");
  CheckMapperOutputDirectory(output_dir);
  std::error_code ec;
  fs::create_directories(output_dir, ec);
  Check(fs::is_directory(output_dir, ec), output_dir + ": cannot create mapper output directory");
  Run("mapper", Concat(Concat(kCommonArgs, {"--database_path", database, "--image_path", image_dir,
                                            "--output_path", output_dir}),
                       extra));
  return ListSubModels(output_dir);
}

void ColmapRunner::FeatureExtractor(const std::string& database, const std::string& image_dir,
                                    const Args& extra) {
  Check(fs::is_directory(image_dir), image_dir + ": no such image directory");
  Run("feature_extractor", Concat(Concat(kCommonArgs, {"--database_path", database, "--image_path",
                                                       image_dir, "--SiftExtraction.use_gpu", "0"}),
                                  extra));
}

void ColmapRunner::ExhaustiveMatcher(const std::string& database, const Args& extra) {
  Check(fs::is_regular_file(database), database + ": no such database file");
  Run("exhaustive_matcher",
      Concat(Concat(kCommonArgs, {"--database_path", database, "--SiftMatching.use_gpu", "0"}),
             extra));
}

}  // namespace geodesc::colmap
