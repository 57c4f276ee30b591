#include "evaluation/study_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "evaluation/rows_file.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

// The JSON at `path`, or null where the file is absent (a row not scored yet).
json ReadJsonIfPresent(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return nullptr;
  json j = json::parse(ReadFileText(path.string()), nullptr, false);
  Check(!j.is_discarded() && j.is_object(), path.string() + ": not a JSON object");
  return j;
}

// A value as the table shows it: configs store single-precision floats
// (0.15 is 0.15000000596046448 as a double), so six significant digits.
std::string ValueText(const json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (!value.is_number_float()) return value.dump();
  std::ostringstream out;
  out << std::setprecision(6) << value.get<double>();
  return out.str();
}

// Keys whose value differs from the baseline's, as "key: value"; the run's
// name and bookkeeping keys do not count as changes. A key one record lacks
// (the trainer wrote fewer keys then) has its value in `defaults`, where that
// holds it.
std::vector<std::string> Changes(const json& config, const json& baseline, const json& defaults) {
  static const std::set<std::string> kIgnored = {"name", "comment", "threads", "checkpoint_every_s",
                                                 "snapshot_every", "precision"};
  auto value_in = [&](const json& record, const std::string& key) -> const json* {
    if (record.contains(key)) return &record.at(key);
    if (defaults.is_object() && defaults.contains(key)) return &defaults.at(key);
    return nullptr;
  };
  std::vector<std::string> changes;
  for (const auto& [key, value] : config.items()) {
    if (kIgnored.count(key)) continue;
    if (const json* before = value_in(baseline, key); before && *before == value) continue;
    changes.push_back(key + ": " + ValueText(value));
  }
  for (const auto& [key, value] : baseline.items()) {
    if (kIgnored.count(key) || config.contains(key)) continue;
    const json* now = value_in(config, key);
    if (!now) changes.push_back(key + ": (unset)");
    else if (*now != value) changes.push_back(key + ": " + ValueText(*now));
  }
  return changes;
}

std::string Join(const std::vector<std::string>& parts) {
  std::string s;
  for (const std::string& p : parts) s += (s.empty() ? "" : "; ") + p;
  return s;
}

// "29 scenes", and the variant folder (scenes-k12) where the data is not work/scenes.
std::string DataLabel(const fs::path& data_txt) {
  std::error_code ec;
  if (!fs::is_regular_file(data_txt, ec)) return "?";
  std::istringstream in(ReadFileText(data_txt.string()));
  std::set<std::string> roots;
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    ++n;
    // <root>/<scene>/dataset
    roots.insert(fs::path(line).parent_path().parent_path().filename().string());
  }
  std::string label = std::to_string(n) + " scenes";
  for (const std::string& r : roots)
    if (r != "scenes") label += ", " + r;
  return label;
}

double Number(const json& j, const std::vector<const char*>& path) {
  if (j.is_null()) return kMissing;
  const json* v = &j;
  for (const char* key : path) {
    Check(v->contains(key), std::string("study: a result lacks '") + key + "'");
    v = &v->at(key);
  }
  return v->get<double>();
}

std::string Cell(double v, double scale, int digits) {
  if (std::isnan(v)) return "-";
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v * scale;
  return s.str();
}

std::string Delta(double v, double ref) {
  if (std::isnan(v) || std::isnan(ref)) return "";
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << " (" << (v >= ref ? "+" : "") << 100 * (v - ref) << ")";
  return s.str();
}

// A study's rows file ("name data overrides... [against=ROW]"): the row
// names in order, and the comparators rows name.
struct RowsFile {
  std::vector<std::string> order;                      // row names, in file order
  std::map<std::string, std::string> against;          // a row's against=ROW, where it names one
};

RowsFile ReadRowsFile(const fs::path& rows_txt) {
  RowsFile file;
  std::error_code ec;
  if (!fs::is_regular_file(rows_txt, ec)) return file;
  for (const std::vector<std::string>& words : RowsFileWords(ReadFileText(rows_txt.string()))) {
    file.order.push_back(words[0]);
    for (size_t i = 2; i < words.size(); ++i)
      if (words[i].rfind(kStudyAgainstPrefix, 0) == 0) file.against[words[0]] = words[i].substr(kStudyAgainstPrefix.size());
  }
  return file;
}

// Numbers the distinct preparations of the scenes as rows are read: a row's
// scenes.json joins the first preparation that agrees with it on every scene
// both name (a 10-scene row shares the preparation of the 25-scene rows).
class Preparations {
 public:
  int Of(const json& scenes) {
    Check(scenes.is_object() && !scenes.empty(), "study: scenes.json names no scene");
    for (size_t i = 0; i < known_.size(); ++i) {
      bool agrees = true, overlaps = false;
      for (const auto& [scene, counts] : scenes.items()) {
        if (!known_[i].contains(scene)) continue;
        overlaps = true;
        agrees = agrees && known_[i].at(scene) == counts;
      }
      if (agrees && overlaps) {
        known_[i].update(scenes);
        return static_cast<int>(i) + 1;
      }
    }
    known_.push_back(scenes);
    return static_cast<int>(known_.size());
  }

 private:
  std::vector<json> known_;
};

}  // namespace

std::vector<StudyRow> ReadStudy(const std::string& study_dir, const json& config_defaults) {
  std::error_code ec;
  Check(fs::is_directory(study_dir, ec), study_dir + ": no such study folder");
  const fs::path root(study_dir);
  const json reference = ReadJsonIfPresent(root / "reference" / "config.json");
  Check(!reference.is_null(), study_dir + ": no reference row (reference/config.json)");
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_directory() && fs::is_regular_file(e.path() / "config.json")) dirs.push_back(e.path());
  const RowsFile rows_file = ReadRowsFile(root / "rows.txt");
  const std::vector<std::string>& order = rows_file.order;
  auto rank = [&](const fs::path& d) {
    const std::string name = d.filename().string();
    if (name == "reference") return -1L;
    const auto it = std::find(order.begin(), order.end(), name);
    return static_cast<long>(it - order.begin());  // order.size() for rows not in the file
  };
  std::sort(dirs.begin(), dirs.end(), [&](const fs::path& a, const fs::path& b) {
    const long ra = rank(a), rb = rank(b);
    return ra != rb ? ra < rb : a.filename() < b.filename();
  });
  Preparations preparations;
  std::vector<StudyRow> rows;
  std::vector<json> configs;
  for (const fs::path& d : dirs) {
    configs.push_back(ReadJsonIfPresent(d / "config.json"));
    const json hp = ReadJsonIfPresent(d / "hpatches.json"), oxford = ReadJsonIfPresent(d / "homography.json"),
               graf = ReadJsonIfPresent(d / "graf1-3.json"), patches = ReadJsonIfPresent(d / "patches.json");
    StudyRow r;
    r.name = d.filename().string();
    r.data = DataLabel(d / "data.txt");
    const json scenes = ReadJsonIfPresent(d / "scenes.json");
    if (!scenes.is_null()) r.preparation = preparations.Of(scenes);
    r.steps = configs.back().value("steps", 0);
    r.verification = Number(hp, {"mean", "verification"});
    r.matching = Number(hp, {"mean", "matching"});
    r.retrieval = Number(hp, {"mean", "retrieval"});
    const json blurred = ReadJsonIfPresent(d / "hpatches-blurred.json");
    r.blurred_verification = Number(blurred, {"mean", "verification"});
    r.blurred_matching = Number(blurred, {"mean", "matching"});
    r.blurred_retrieval = Number(blurred, {"mean", "retrieval"});
    r.matching_score = Number(oxford, {"overall", "matching_score"});
    r.recall = Number(oxford, {"overall", "recall"});
    r.graf_correct = Number(graf, {"correct"});
    r.top1 = Number(patches, {"metrics", "matchset_accuracy"});
    rows.push_back(std::move(r));
  }
  // Each row against the closest scored row above it: fewest configuration
  // keys and data changed, on the same preparation where one is above.
  for (size_t i = 1; i < rows.size(); ++i) {
    // A row that names its comparator (against=ROW) is read against it, once that row has a record.
    if (const auto named = rows_file.against.find(rows[i].name); named != rows_file.against.end()) {
      const auto it = std::find_if(rows.begin(), rows.end(), [&](const StudyRow& r) { return r.name == named->second; });
      if (it != rows.end() && it != rows.begin() + i) {
        rows[i].baseline = it->name;
        rows[i].changes = Join(Changes(configs[i], configs[it - rows.begin()], config_defaults));
        continue;
      }
    }
    auto distance = [&](size_t j) {
      return Changes(configs[i], configs[j], config_defaults).size() + (rows[i].data != rows[j].data ? 1 : 0);
    };
    std::vector<size_t> candidates;
    for (size_t j = 0; j < i; ++j)
      if (!std::isnan(rows[j].matching) && rows[j].preparation == rows[i].preparation && rows[i].preparation > 0)
        candidates.push_back(j);
    if (candidates.empty())
      for (size_t j = 0; j < i; ++j)
        if (!std::isnan(rows[j].matching) || j == 0) candidates.push_back(j);
    size_t best = candidates.front(), best_distance = distance(best);
    for (size_t j : candidates)
      if (const size_t d = distance(j); d < best_distance) best = j, best_distance = d;
    rows[i].baseline = rows[best].name;
    rows[i].changes = Join(Changes(configs[i], configs[best], config_defaults));
  }
  return rows;
}

std::string StudyReport(const std::string& study_dir, const json& config_defaults) {
  const std::vector<StudyRow> rows = ReadStudy(study_dir, config_defaults);
  auto row_named = [&](const std::string& name) -> const StudyRow& {
    return *std::find_if(rows.begin(), rows.end(), [&](const StudyRow& r) { return r.name == name; });
  };
  std::ostringstream md;
  md << "## Training study: what holds generalisation back\n\n"
        "`scripts/study.sh` trains `configs/study/reference.json` once per row of `configs/study/rows.txt`, each "
        "row changing one factor (`geodesc train --set`), for the same number of steps with the same seed and the "
        "same held-out scenes, and scores each run's last model. Each row is read against the closest scored row "
        "above it (the fewest configuration keys and data changed), trained on the same preparation of the scenes "
        "where there is one: COLMAP's mapper is not deterministic, so each fresh preparation (a new machine) gives "
        "slightly different data, and the data column numbers the preparations in the order rows first used them. "
        "Columns: HPatches-format mAP in % on the upright Oxford-made set (verification / matching / retrieval; "
        "matching's change against the row read against in brackets), Oxford matching score / recall in %, "
        "correct matches of graf 1 -> 3 through `geodesc match`, match-set top-1 in % on the held-out scenes, "
        "then HPatches-format again with each patch blurred to the model's training blur after the resize "
        "(`eval hpatches --input-blur`: 32 level_blur / k pixels, the blur of the patches the model was trained on "
        "and cuts itself). \"-\": not scored yet. Records: `docs/results/study/<row>/`.\n\n"
        "| row | against | changes | data | steps | V / M / R | Oxford MS / recall | graf 1-3 | held-out top-1 | "
        "V / M / R, input blurred |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const StudyRow& r : rows) {
    const bool first = r.baseline.empty();
    const std::string delta = first ? "" : Delta(r.matching, row_named(r.baseline).matching);
    const std::string hp = Cell(r.verification, 100, 1) + " / " + Cell(r.matching, 100, 1) + delta + " / " +
                           Cell(r.retrieval, 100, 1);
    const std::string data =
        r.data + (r.preparation > 0 ? ", preparation " + std::to_string(r.preparation) : std::string());
    md << "| " << r.name << " | " << (first ? "" : "`" + r.baseline + "`") << " | "
       << (r.changes.empty() ? "(none)" : r.changes) << " | " << data << " | " << r.steps << " | " << hp << " | "
       << Cell(r.matching_score, 100, 1) << " / " << Cell(r.recall, 100, 1) << " | " << Cell(r.graf_correct, 1, 0)
       << " | " << Cell(r.top1, 100, 1) << " | " << Cell(r.blurred_verification, 100, 1) << " / "
       << Cell(r.blurred_matching, 100, 1)
       << (first ? "" : Delta(r.blurred_matching, row_named(r.baseline).blurred_matching)) << " / "
       << Cell(r.blurred_retrieval, 100, 1) << " |\n";
  }
  md << "\n";
  const fs::path conclusion = fs::path(study_dir) / "CONCLUSION.md";
  std::error_code ec;
  if (fs::is_regular_file(conclusion, ec)) md << ReadFileText(conclusion.string()) << "\n";
  return md.str();
}

}  // namespace geodesc
