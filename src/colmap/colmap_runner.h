// Running the `colmap` program (COLMAP 3.8, CPU build) as a subprocess for
// geometric verification, mapping, and COLMAP's own SIFT baseline. Every run
// is headless (QT_QPA_PLATFORM=offscreen), CPU-only, and logs its stdout and
// stderr to <log_dir>/<subcommand>.log (replaced by the next run of the same
// subcommand); a failure throws Error naming the subcommand and the log.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace geodesc::colmap {

class Database;

// The colmap executable on PATH; throws Error if there is none.
std::string FindColmap();
// As FindColmap, but empty instead of throwing (for tests that skip).
std::string FindColmapOrEmpty();

// Writes COLMAP's match list: one "name1 name2" line per pair. Throws Error
// for names COLMAP cannot parse (empty, or containing whitespace).
void WritePairsFile(const std::string& path,
                    const std::vector<std::pair<std::string, std::string>>& pairs);
// Throws Error naming the pairs file `path` if COLMAP could not read image
// `name` in it (as WritePairsFile does): for checks before the work.
void CheckPairName(const std::string& name, const std::string& path);
// The pairs file for every image pair that has a row in `database`'s matches table.
void WriteMatchedPairsFile(const Database& database, const std::string& path);

// The mapper's sub-model directories under `output_dir` ("0", "1", ...), in
// numeric order; empty if there are none.
std::vector<std::string> ListSubModels(const std::string& output_dir);

// Throws Error naming `output_dir` unless Mapper can write its sub-models
// there: not a file, and no sub-models of an earlier run in it.
void CheckMapperOutputDirectory(const std::string& output_dir);

class ColmapRunner {
 public:
  using Args = std::vector<std::string>;

  // `binary`: a path, or a name looked up on PATH; empty: FindColmap().
  // Creates `log_dir` if needed.
  explicit ColmapRunner(std::string log_dir, const std::string& binary = "");

  const std::string& binary() const { return binary_; }
  const std::string& log_dir() const { return log_dir_; }
  // Kill runs that take longer than this (0 = no limit, the default).
  void set_timeout_seconds(double seconds) { timeout_seconds_ = seconds; }

  // Runs `colmap <subcommand> <args...>`; returns the log path.
  std::string Run(const std::string& subcommand, const Args& args);

  // Geometric verification of the matches already in the database, for the
  // pairs listed in `pairs_path` (COLMAP skips matching for pairs that have
  // matches). Writes two_view_geometries.
  void MatchesImporter(const std::string& database, const std::string& pairs_path,
                       const Args& extra = {});
  // Incremental mapping into `output_dir` (created; must not already hold
  // sub-models). Returns the sub-model directories written; may be empty if
  // nothing could be reconstructed.
  std::vector<std::string> Mapper(const std::string& database, const std::string& image_dir,
                                  const std::string& output_dir, const Args& extra = {});
  // COLMAP's SIFT baseline: extraction into a new or existing database, then
  // exhaustive matching with verification.
  void FeatureExtractor(const std::string& database, const std::string& image_dir,
                        const Args& extra = {});
  void ExhaustiveMatcher(const std::string& database, const Args& extra = {});

 private:
  std::string log_dir_;
  std::string binary_;
  double timeout_seconds_ = 0;
};

}  // namespace geodesc::colmap
