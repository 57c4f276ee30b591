#include "evaluation/reconstruction_report.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "evaluation/markdown_table.h"
#include "evaluation/rows_file.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc {
namespace fs = std::filesystem;
using nlohmann::json;
using markdown::DescriptorLabel;
using markdown::Fixed;
using markdown::Row;
using markdown::Rule;
using markdown::Thousands;

namespace {

struct StudyRowSpec {
  std::string name;
  std::vector<std::string> descriptors;  // "sift", "geodesc", "colmap"
  std::vector<std::string> flags;        // words, as the script passes them
};

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::vector<StudyRowSpec> ReadRows(const fs::path& path) {
  std::error_code ec;
  Check(fs::is_regular_file(path, ec), path.string() + ": no rows file (scripts/reconstruction_study.sh writes it)");
  std::vector<StudyRowSpec> rows;
  for (const std::vector<std::string>& w : RowsFileWords(ReadFileText(path.string()))) {
    Check(w.size() >= 2, path.string() + ": a row needs a name and its descriptors: '" + w[0] + "'");
    rows.push_back({w[0], Split(w[1], ','), std::vector<std::string>(w.begin() + 2, w.end())});
  }
  return rows;
}

// Flag groups ("--ratio 0.8", "--guided"): a flag with the words up to the next flag.
std::vector<std::string> FlagGroups(const std::vector<std::string>& words) {
  std::vector<std::string> groups;
  for (const std::string& w : words) {
    if (w.rfind("--", 0) == 0 || groups.empty()) groups.push_back(w);
    else groups.back() += " " + w;
  }
  return groups;
}

// The flag groups that configure the path (--mapping-runs only repeats the
// measurement, --colmap-sift names the pipeline).
std::vector<std::string> ConfigurationGroups(const std::vector<std::string>& words) {
  std::vector<std::string> groups;
  for (const std::string& g : FlagGroups(words))
    if (g.rfind("--mapping-runs", 0) != 0) groups.push_back(g);
  return groups;
}

// What a row changes against another: groups added (+) and removed (-).
std::vector<std::string> ChangedGroups(const std::vector<std::string>& now, const std::vector<std::string>& before) {
  const std::vector<std::string> a = ConfigurationGroups(now), b = ConfigurationGroups(before);
  std::vector<std::string> changes;
  for (const std::string& g : a)
    if (std::find(b.begin(), b.end(), g) == b.end()) changes.push_back("`" + g + "`");
  for (const std::string& g : b)
    if (std::find(a.begin(), a.end(), g) == a.end()) changes.push_back("drops `" + g + "`");
  return changes;
}

struct ShownRow {
  std::string name;
  std::vector<std::string> flags;
};

// The change against the closest row above (fewest changed groups; the later
// one on a tie), so that a side row reads against the row it varies, not the
// side row before it. A row other than the one just above is named; with no
// row above, every flag is a change.
std::string Change(const std::vector<std::string>& now, const std::vector<ShownRow>& above) {
  if (above.empty()) return Change(now, {ShownRow{}});
  size_t best = above.size() - 1;
  std::vector<std::string> changes = ChangedGroups(now, above[best].flags);
  for (size_t i = above.size() - 1; i-- > 0;) {
    std::vector<std::string> c = ChangedGroups(now, above[i].flags);
    if (c.size() < changes.size()) best = i, changes = std::move(c);
  }
  std::string s;
  for (const std::string& c : changes) s += (s.empty() ? "" : ", ") + c;
  if (best + 1 == above.size()) return s.empty() ? "(as the row above)" : s;
  return "against `" + above[best].name + "`: " + (s.empty() ? "(the same)" : s);
}

json ReadJson(const fs::path& path) {
  json j = json::parse(ReadFileText(path.string()), nullptr, false);
  Check(!j.is_discarded() && j.is_object(), path.string() + ": not a JSON object");
  return j;
}

double Seconds(const json& j) {
  double total = 0;
  if (j.contains("seconds"))
    for (const auto& [stage, v] : j.at("seconds").items()) total += v.get<double>();
  return total;
}

// "verified / points" share (%) off the true epipolar geometry by more than
// 4 px, from `eval consistency` (scenes with ground-truth cameras).
std::string OffGeometry(const fs::path& record) {
  std::error_code ec;
  if (!fs::is_regular_file(record, ec)) return "-";
  const json j = ReadJson(record);
  const json* verified = j.contains("verified_matches") ? &j.at("verified_matches") : nullptr;
  const std::string v = verified ? Fixed(100 * verified->at("fraction_above_px").at("4").get<double>(), 1) : "-";
  return v + " / " + Fixed(100 * j.at("tracks").at("points_above_px").at("4").get<double>(), 1);
}

std::string Ratio(double v, double ref) { return ref > 0 ? " (" + Fixed(v / ref, 2) + "x)" : ""; }

std::string Accuracy(const json& j, const char* key, int digits) {
  if (!j.contains("camera_accuracy")) return "-";
  return Fixed(j.at("camera_accuracy").at(key).get<double>(), digits);
}

// min-max over the mapping runs (or the one run) of a statistic.
std::string Spread(const json& j, const char* key, bool thousands) {
  std::vector<double> v;
  if (j.contains("mapping_runs"))
    for (const json& r : j.at("mapping_runs")) v.push_back(r.at(key).get<double>());
  else
    v.push_back(j.at(key).get<double>());
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  double mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  auto f = [&](double x) { return thousands ? Thousands(x) : Fixed(x, 2); };
  return f(mean) + " (" + f(*lo) + " - " + f(*hi) + ")";
}

}  // namespace

std::string ReconstructionReport(const std::string& dir) {
  const fs::path root(dir);
  const std::vector<StudyRowSpec> rows = ReadRows(root / "rows.txt");
  std::vector<fs::path> scenes;
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_directory()) scenes.push_back(e.path());
  std::sort(scenes.begin(), scenes.end());
  std::ostringstream md;
  md << "\n## Reconstruction path against COLMAP's own SIFT pipeline\n\n"
     << "`scripts/reconstruction_study.sh` runs every row of `configs/reconstruction/rows.txt` through `geodesc eval "
        "sfm` (our features and matching, COLMAP's verification and mapper) and COLMAP's own SIFT pipeline "
        "(`--colmap-sift`: feature_extractor + exhaustive_matcher + mapper) in the same run. Each row changes one "
        "thing against a row above (the change column: against the closest one, named when it is not the row just "
        "above); every row is measured with SIFT descriptors and with the "
        "default GeoDesc model, so that what keypoints and matching gain is told apart from what the descriptor "
        "gains. Points and observations in brackets: the ratio to COLMAP SIFT with its defaults (row `colmap`). "
        "Keypoints, raw matches and verified matches are counted in the database; seconds are the whole path "
        "(features, matching, verification, mapping, refinement) on a 2-core machine shared with other jobs. "
        "Off true geometry (scenes with ground-truth cameras; `geodesc eval consistency`): the share of verified "
        "matches, and of 3D points with a pair of observations, more than 4 px from the true epipolar lines.\n";
  for (const fs::path& scene : scenes) {
    std::map<std::string, json> found;
    for (const auto& e : fs::directory_iterator(scene))
      if (e.path().extension() == ".json") found[e.path().stem().string()] = ReadJson(e.path());
    if (found.empty()) continue;
    const auto base = found.find("colmap-colmap");
    const double ref_points = base != found.end() ? base->second.value("sparse_points", 0.0) : 0;
    const double ref_obs = base != found.end() ? base->second.value("observations", 0.0) : 0;
    md << "\n### " << scene.filename().string() << "\n\n";
    const std::vector<std::string> header = {"row", "change", "descriptor", "keypoints", "matches / verified",
                                             "registered", "points", "observations", "track", "reproj. px",
                                             "position error m", "rotation error deg", "off true geometry %",
                                             "seconds"};
    md << Row(header) << Rule(header.size());
    // COLMAP's rows are compared with COLMAP's, ours with ours; the first of each shows its flags.
    std::vector<ShownRow> above_ours, above_colmap;
    std::vector<std::string> spread_names;
    for (const StudyRowSpec& row : rows) {
      const bool colmap = row.descriptors == std::vector<std::string>{"colmap"};
      std::vector<ShownRow>& above = colmap ? above_colmap : above_ours;
      // Against the row above that this scene has a record of (rows left out
      // on a scene would otherwise hide a change).
      bool present = false;
      for (const std::string& d : row.descriptors) present = present || found.count(row.name + "-" + d) > 0;
      if (!present) continue;
      const std::string change = !colmap && above.empty() ? "" : Change(row.flags, above);
      above.push_back({row.name, row.flags});
      for (const std::string& d : row.descriptors) {
        const auto it = found.find(row.name + "-" + d);
        if (it == found.end()) continue;
        const json& j = it->second;
        const double points = j.value("sparse_points", 0.0), obs = j.value("observations", 0.0);
        md << Row({"`" + row.name + "`", change, DescriptorLabel(d), Thousands(j.value("keypoints", 0.0)),
                   Thousands(j.value("matches", 0.0)) + " / " + Thousands(j.value("verified_matches", 0.0)),
                   std::to_string(j.value("registered_images", 0)) + "/" + std::to_string(j.value("images", 0)),
                   Thousands(points) + Ratio(points, ref_points), Thousands(obs) + Ratio(obs, ref_obs),
                   Fixed(j.value("mean_track_length", 0.0), 2), Fixed(j.value("mean_reprojection_error_px", 0.0), 2),
                   Accuracy(j, "median_position_error", 4), Accuracy(j, "median_rotation_error_deg", 3),
                   OffGeometry(scene / "consistency" / (it->first + ".json")), Fixed(Seconds(j), 0)});
        if (j.contains("mapping_runs")) spread_names.push_back(it->first);
      }
    }
    // Model-view pictures (the baseline's and the defaults' row), linked from the
    // folder above the results folder, where RESULTS.md is.
    std::vector<std::string> pictures;
    for (const auto& e : fs::directory_iterator(scene))
      if (e.path().extension() == ".png") pictures.push_back(e.path().filename().string());
    std::sort(pictures.begin(), pictures.end());
    if (!pictures.empty()) {
      const fs::path docs = fs::absolute(root).parent_path().parent_path();
      md << "\n";
      for (const std::string& p : pictures)
        md << "![" << scene.filename().string() << " " << fs::path(p).stem().string() << "]("
           << fs::relative(fs::absolute(scene / p), docs).generic_string() << ")\n";
    }
    if (!spread_names.empty()) {
      md << "\nRepeated runs from the same features (`--mapping-runs`: COLMAP's verification, and for its own "
            "pipeline its matching, then the mapper, each time; RANSAC and the mapper are not deterministic): "
            "mean (min - max) over the runs.\n\n";
      const std::vector<std::string> h = {"row", "descriptor", "runs", "repeated", "points", "observations",
                                          "track", "reproj. px"};
      md << Row(h) << Rule(h.size());
      for (const std::string& name : spread_names) {
        const json& j = found.at(name);
        const size_t dash = name.rfind('-');
        md << Row({"`" + name.substr(0, dash) + "`", DescriptorLabel(name.substr(dash + 1)),
                   std::to_string(j.at("mapping_runs").size()),
                   // Records made before the verification was repeated too say nothing.
                   j.value("repeats", std::string("mapping only")), Spread(j, "sparse_points", true),
                   Spread(j, "observations", true), Spread(j, "mean_track_length", false),
                   Spread(j, "mean_reprojection_error_px", false)});
      }
    }
  }
  std::error_code ec;
  if (fs::is_regular_file(root / "CONCLUSION.md", ec)) md << "\n" << ReadFileText((root / "CONCLUSION.md").string());
  md << "\nRows (flags of `geodesc eval sfm` per row, from `" << (root / "rows.txt").string() << "`):\n\n";
  for (const StudyRowSpec& row : rows) {
    std::string flags;
    for (const std::string& f : row.flags) flags += (flags.empty() ? "" : " ") + f;
    std::string ds;
    for (const std::string& d : row.descriptors) ds += (ds.empty() ? "" : ", ") + DescriptorLabel(d);
    md << "- `" << row.name << "` (" << ds << "): `" << (flags.empty() ? "(defaults)" : flags) << "`\n";
  }
  return md.str();
}

}  // namespace geodesc
