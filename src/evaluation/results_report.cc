#include "evaluation/results_report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "evaluation/markdown_table.h"
#include "evaluation/reconstruction_report.h"
#include "evaluation/study_report.h"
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

struct Result {
  std::string file;  // name within the results folder
  json j;
};

std::string Kind(const Result& r) {
  if (r.j.contains("benchmark")) return r.j.at("benchmark").get<std::string>();
  // Files written before the benchmarks tagged themselves.
  if (r.j.contains("change_types")) return "homography";
  if (r.j.contains("correct_inliers")) return "match";
  if (r.j.contains("verification") && r.j.contains("retrieval")) return "hpatches";
  return "";
}

// "GeoDesc ca7dc266 uint8": descriptor, model (GeoDesc), precision, affine patches.
std::string Label(const json& j, const std::string& descriptor_key = "descriptor") {
  const std::string d = j.value(descriptor_key, std::string("?"));
  std::string label = DescriptorLabel(d);
  const char* key = j.contains("model") ? "model" : "model_id";  // match JSONs say model_id
  std::string model = j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "";
  // An id is shortened to 8 hex digits; a model given as a path (older sfm JSONs) by its file name.
  if (model.find_first_of("/.") != std::string::npos) model = fs::path(model).stem().string();
  else model = model.substr(0, 8);
  if (d == "geodesc" && !model.empty()) label += " " + model;
  // Models other than the shipped one (the ablation runs) carry their config name.
  const std::string name = j.value("model_name", std::string());
  if (d == "geodesc" && !name.empty()) label += " (" + name + ")";
  const int dims = j.value("dims", 0);
  if (dims > 0 && dims < 128) label += " " + std::to_string(dims) + "-d";
  if (j.value("quantized", false)) label += " uint8";
  if (j.value("affine_shape", false)) label += " affine";
  // Results written before the step was recorded used 2^0.25.
  if (const int pool = j.value("domain_pooling", 1); pool > 1)
    label += " pooled x" + std::to_string(pool) + " (2^" + Fixed(j.value("pooling_step", 0.25), 3) + ")";
  // HPatches patches blurred before describing (eval hpatches --input-blur / --input-blur-px).
  if (const double blur = j.value("input_blur", 0.0); blur > 0) label += " (input blurred " + Fixed(blur, 2) + " px)";
  return label;
}

int DescriptorOrder(const std::string& label) {
  if (label.rfind("COLMAP", 0) == 0) return 0;
  if (label.rfind("SIFT", 0) == 0) return 1;
  if (label.rfind("RootSIFT", 0) == 0) return 2;
  if (label.rfind("DSP-SIFT", 0) == 0) return 3;
  return 4;
}

using LabelledResults = std::vector<std::pair<std::string, const Result*>>;

void SortByDescriptor(LabelledResults* v) {
  std::stable_sort(v->begin(), v->end(), [](const auto& a, const auto& b) {
    const int oa = DescriptorOrder(a.first), ob = DescriptorOrder(b.first);
    return oa != ob ? oa < ob : a.first < b.first;
  });
}

// The results with their labels, in descriptor order (COLMAP, SIFT, RootSIFT, DSP-SIFT, learned).
LabelledResults ByDescriptor(const std::vector<const Result*>& rs) {
  LabelledResults v;
  for (const Result* r : rs) v.push_back({Label(r->j), r});
  SortByDescriptor(&v);
  return v;
}

std::string Sources(const std::vector<const Result*>& rs) {
  std::string s;
  for (const Result* r : rs) s += (s.empty() ? "" : ", ") + ("[" + r->file + "](results/" + r->file + ")");
  return "Sources: " + s + ".\n\n";
}

void Homography(const std::vector<const Result*>& rs, std::ostringstream& md) {
  md << "## Oxford pairwise matching (paper §4.2, Heinly et al.)\n\n"
        "`geodesc eval homography --descriptor D [--quantize] --json docs/results/homography-D.json` on the 8 Oxford "
        "sequences (img1 against img2..img6): the same SIFT keypoints for every descriptor, mutual nearest neighbours, "
        "no ratio test; a match is correct within the stated pixel threshold under the ground-truth homography. "
        "Matching score = correct / keypoints of img1 inside imgN; recall = correct / true matches (the smaller of the number of img1 keypoints with an imgN keypoint within the threshold and vice versa: the most a one-to-one matching can get right). "
        "Values in %: matching score / recall.\n\n";
  const LabelledResults cols = ByDescriptor(rs);
  // The paper's Table 4 (Heinly's own image sets by change type, not these Oxford pairs).
  // Columns: SIFT, DSP-SIFT, GeoDesc (Planar is "viewpoint", Scale-rotation "zoom+rotation").
  const std::map<std::string, std::array<std::string, 3>> paper = {
      {"blur", {"12.4 / 41.0", "14.3 / 47.3", "14.4 / 47.7"}},
      {"jpeg", {"31.9 / 60.7", "35.1 / 66.9", "34.7 / 66.1"}},
      {"exposure", {"32.9 / 78.2", "34.8 / 82.6", "36.3 / 86.4"}},
      {"viewpoint", {"23.8 / 48.2", "24.8 / 50.4", "29.1 / 59.1"}},
      {"zoom+rotation", {"12.6 / 29.6", "12.0 / 28.1", "14.3 / 33.7"}}};
  std::vector<std::string> header = {"change"};
  for (const auto& c : cols) header.push_back(c.first);
  header.push_back("paper SIFT");
  header.push_back("paper DSP-SIFT");
  header.push_back("paper GeoDesc");
  md << Row(header) << Rule(header.size());
  auto cell = [](const json& m) {
    return Fixed(100 * m.at("matching_score").get<double>(), 1) + " / " + Fixed(100 * m.at("recall").get<double>(), 1);
  };
  for (const std::string type : {"blur", "jpeg", "exposure", "viewpoint", "zoom+rotation", "overall"}) {
    std::vector<std::string> row = {type};
    for (const auto& c : cols) {
      const json& j = c.second->j;
      if (type == "overall") row.push_back(cell(j.at("overall")));
      else row.push_back(j.at("change_types").contains(type) ? cell(j.at("change_types").at(type)) : "");
    }
    for (size_t k = 0; k < 3; ++k) row.push_back(paper.count(type) ? paper.at(type)[k] : "");
    md << Row(row);
  }
  md << "\nThe paper's columns come from Heinly's image sets grouped by change type, not from these Oxford pairs: "
        "they are beside ours for orientation only.\n\n"
     << Sources(rs);
}

void PairMatch(const std::vector<const Result*>& rs, std::ostringstream& md) {
  md << "## Oxford graf 1 -> 3 through `geodesc match` (ratio test on)\n\n"
     << Row({"descriptor", "ratio", "putative", "inliers", "correct (px)"}) << Rule(5);
  const LabelledResults rows = ByDescriptor(rs);
  for (const auto& [label, r] : rows) {
    const json& j = r->j;
    md << Row({label, Fixed(j.value("ratio", 0.0), 2), Thousands(j.at("matches").size()),
               Thousands(j.value("inliers", 0)),
               Thousands(j.value("correct", 0)) + " (" + Fixed(j.value("gt_threshold_px", 0.0), 0) + ")"});
  }
  md << "\n" << Sources(rs);
}

void Sfm(const std::vector<const Result*>& rs, std::ostringstream& md) {
  md << "## SfM on the ETH benchmark's Strecha scenes (paper §4.3)\n\n"
        "`geodesc eval sfm --images ../shared/data/eval/strecha/SCENE --work DIR --descriptor D [--colmap-sift]`: "
        "features (budget 8192 per image) -> mutual nearest neighbours, no ratio test (as the paper) -> COLMAP "
        "database -> `colmap matches_importer` -> `colmap mapper`; statistics of the largest model. COLMAP SIFT is "
        "COLMAP's own pipeline (feature_extractor with the same budget, exhaustive_matcher with its defaults: ratio "
        "0.8, cross-check). Camera accuracy (beyond the paper): the reconstruction's camera centres aligned to "
        "`gt_dense_cameras` by a least-squares similarity, median position error in metres and rotation error in "
        "degrees.\n\n";
  // The paper's Table 5 (ETH benchmark), SIFT, DSP-SIFT and GeoDesc rows.
  struct Published { const char* method; int reg; const char* points; const char* obs; const char* track; const char* err; };
  const std::map<std::string, std::vector<Published>> paper = {
      {"fountain-P11", {{"paper SIFT", 11, "10,004", "44K", "4.49", "0.30"}, {"paper DSP-SIFT", 11, "14,785", "71K", "4.80", "0.41"},
                        {"paper GeoDesc", 11, "16,687", "83K", "4.99", "0.46"}}},
      {"herzjesu-P8", {{"paper SIFT", 8, "4,916", "19K", "4.00", "0.32"}, {"paper DSP-SIFT", 8, "7,760", "32K", "4.19", "0.45"},
                       {"paper GeoDesc", 8, "8,720", "38K", "4.34", "0.55"}}}};
  std::map<std::string, LabelledResults> by_scene;
  for (const Result* r : rs) {
    json j = r->j;
    std::string label = Label(j, "method");
    if (j.value("ratio", 0.0) > 0) label += " ratio " + Fixed(j.at("ratio").get<double>(), 2);
    by_scene[j.value("scene", std::string("?"))].push_back({label, r});
  }
  md << Row({"scene", "method", "images", "registered", "sparse points", "observations", "track length",
             "reproj. error px", "median position error m", "median rotation error deg"})
     << Rule(10);
  for (auto& [scene, rows] : by_scene) {
    SortByDescriptor(&rows);
    bool first = true;
    for (const auto& [label, r] : rows) {
      const json& j = r->j;
      std::string pos, rot;
      if (j.contains("camera_accuracy")) {
        pos = Fixed(j.at("camera_accuracy").at("median_position_error").get<double>(), 4);
        rot = Fixed(j.at("camera_accuracy").at("median_rotation_error_deg").get<double>(), 3);
      }
      md << Row({first ? scene : "", label, std::to_string(j.value("images", 0)),
                 std::to_string(j.value("registered_images", 0)), Thousands(j.value("sparse_points", 0)),
                 Thousands(j.value("observations", 0)), Fixed(j.value("mean_track_length", 0.0), 2),
                 Fixed(j.value("mean_reprojection_error_px", 0.0), 2), pos, rot});
      first = false;
    }
    if (paper.count(scene))
      for (const Published& p : paper.at(scene))
        md << Row({"", p.method, "", std::to_string(p.reg), p.points, p.obs, p.track, p.err, "", ""});
  }
  md << "\n" << Sources(rs);
}

// The descriptor a ratio study is about (the one that is not its baseline).
std::string RatioDescriptor(const json& j) {
  std::string d;
  for (auto& [name, v] : j.at("descriptors").items())
    if (name != j.at("baseline").get<std::string>()) d = name;
  return d.empty() ? j.at("baseline").get<std::string>() : d;
}

std::string RatioLabel(const json& j) {
  return Label(json{{"descriptor", RatioDescriptor(j)},
                    {"model", j.value("model", std::string())},
                    {"model_name", j.value("model_name", std::string())},
                    {"quantized", j.value("quantized", false)}});
}

void Ratio(const std::vector<const Result*>& rs, std::ostringstream& md) {
  md << "## Ratio criterion (paper §5.1)\n\n"
        "`geodesc eval ratio --descriptor D --json ... --plot ...`: nearest-neighbour matches on Oxford img1-imgN "
        "(correct within the homography threshold) and consecutive Strecha pairs (correct within the epipolar "
        "threshold of the true cameras); precision = correct / putative among matches with d1/d2 <= r. The ratio "
        "for D is where its precision equals the baseline's at Lowe's 0.8.\n\n"
     << Row({"descriptor", "samples", "baseline", "baseline precision", "matching ratio", "paper"}) << Rule(6);
  for (const Result* r : rs) {
    const json& j = r->j;
    const std::string d = RatioDescriptor(j);
    md << Row({RatioLabel(j), Thousands(j.at("descriptors").at(d).at("samples").get<double>()),
               DescriptorLabel(j.at("baseline").get<std::string>()) + " at " + Fixed(j.at("baseline_ratio").get<double>(), 2),
               Fixed(j.at("baseline_precision").get<double>(), 3), Fixed(j.at("matching_ratio").get<double>(), 3),
               d == "geodesc" ? "0.89 (precision 0.70 vs SIFT 0.69)" : ""});
  }
  md << "\n" << Sources(rs);
}

void Compactness(const std::vector<const Result*>& rs, std::ostringstream& md) {
  md << "## Compactness (paper §5.2)\n\n"
        "`geodesc eval compactness --descriptor D`: PCA of every descriptor of the evaluation images; Compact-Dim = "
        "the fewest principal directions that keep the stated share of the variance.\n\n"
     << Row({"descriptor", "descriptors", "images", "threshold", "Compact-Dim", "paper (4M descriptors)"}) << Rule(6);
  const LabelledResults rows = ByDescriptor(rs);
  for (const auto& [label, r] : rows) {
    const json& j = r->j;
    const std::string d = j.value("descriptor", std::string());
    md << Row({label, Thousands(j.at("descriptors").get<double>()), std::to_string(j.value("images", 0)),
               Fixed(j.value("threshold", 0.9), 2), std::to_string(j.at("compact_dim").get<int>()),
               d == "sift" ? "56" : d == "geodesc" ? "100" : ""});
  }
  md << "\n" << Sources(rs);
}

// The published HPatches figures for a result: the benchmark paper's for the
// baselines, the GeoDesc paper's Table 2 row for an ablation model (by its
// config name), Table 3 (= Table 2 config 5) for GeoDesc.
std::string PublishedHPatches(const json& j) {
  const std::string d = j.value("descriptor", std::string()), name = j.value("model_name", std::string());
  if (d == "sift") return "65.0 / 25.4 / 41.8";
  if (d == "rootsift") return "58.7 / 27.2 / 42.4";
  // The paper's figures are of 128-d descriptors: none for a PCA-compacted row.
  const int dims = j.value("dims", 0);
  if (d != "geodesc" || (dims > 0 && dims < 128)) return "";
  const std::map<std::string, std::string> table2 = {{"config2", "90.1 / 57.0 / 73.2 (Table 2 config 2)"},
                                                     {"config3", "89.9 / 50.2 / 70.4 (Table 2 config 3)"},
                                                     {"config4", "90.9 / 58.5 / 74.5 (Table 2 config 4)"}};
  for (const auto& [prefix, figures] : table2)
    if (name.rfind(prefix, 0) == 0) return figures;
  return "91.1 / 59.1 / 74.9";
}

// Sets cut by `hpatches-make --oriented` (the release's canonical orientation);
// results without the key come from upright sets.
bool Oriented(const json& j) { return j.contains("oriented") && j.at("oriented").is_boolean() && j.at("oriented").get<bool>(); }

// Each descriptor on the upright set beside the oriented one.
void UprightAgainstOriented(const LabelledResults& rows, std::ostringstream& md) {
  std::map<std::string, std::pair<const Result*, const Result*>> pairs;  // label -> (upright, oriented)
  for (const auto& [label, r] : rows) (Oriented(r->j) ? pairs[label].second : pairs[label].first) = r;
  LabelledResults both;
  for (const auto& [label, p] : pairs)
    if (p.first && p.second) both.push_back({label, p.first});
  if (both.empty()) return;
  SortByDescriptor(&both);
  auto vmr = [](const json& j) {
    const json& m = j.at("mean");
    return Fixed(100 * m.at("verification").get<double>(), 1) + " / " + Fixed(100 * m.at("matching").get<double>(), 1) +
           " / " + Fixed(100 * m.at("retrieval").get<double>(), 1);
  };
  md << "\nUpright against oriented patches (`hpatches-make --oriented`: each region turned to its dominant "
        "gradient orientation, as the HPatches release cuts them; same sequences, detectors and jitter):\n\n"
     << Row({"descriptor", "upright V / M / R", "oriented V / M / R", "matching change"}) << Rule(4);
  for (const auto& [label, upright] : both) {
    const json& o = pairs[label].second->j;
    const double dm = 100 * (o.at("mean").at("matching").get<double>() - upright->j.at("mean").at("matching").get<double>());
    md << Row({label, vmr(upright->j), vmr(o), (dm >= 0 ? "+" : "") + Fixed(dm, 1)});
  }
}

void Hpatches(const std::vector<const Result*>& rs, std::ostringstream& md) {
  md << "## HPatches protocol (paper §4.1)\n\n"
        "`geodesc eval hpatches-make --sequences ../shared/data/eval/oxford --out HP` builds an HPatches-format patch "
        "set from the 8 Oxford sequences (the HPatches release is not on this machine; see docs/HPATCHES.md); "
        "`geodesc eval hpatches --data HP --descriptor D` computes the three tasks as the official benchmark does. "
        "mAP in %. **Our Oxford-made set is not the HPatches release: the published figures are for orientation "
        "only.**\n\n"
     << Row({"descriptor", "data", "verification", "matching", "retrieval", "published (HPatches full)"}) << Rule(6);
  const LabelledResults all = ByDescriptor(rs);
  LabelledResults rows;  // the upright sets; the oriented ones are compared below
  for (const auto& lr : all)
    if (!Oriented(lr.second->j)) rows.push_back(lr);
  auto pct = [](const json& v) { return Fixed(100 * v.get<double>(), 1); };
  for (const auto& [label, r] : rows) {
    const json& j = r->j;
    md << Row({label, fs::path(j.value("data", std::string())).filename().string(), pct(j.at("mean").at("verification")),
               pct(j.at("mean").at("matching")), pct(j.at("mean").at("retrieval")), PublishedHPatches(j)});
  }
  md << "\nPer level (easy / hard / tough):\n\n"
     << Row({"descriptor", "verification inter", "verification intra", "matching view", "matching illum", "retrieval"})
     << Rule(6);
  for (const auto& [label, r] : rows) {
    const json& j = r->j;
    auto levels = [&](auto get) {
      std::string s;
      for (const char* l : {"e", "h", "t"}) s += (s.empty() ? "" : " / ") + get(l);
      return s;
    };
    md << Row({label, levels([&](const char* l) { return pct(j.at("verification").at(l).at("inter").at("ap")); }),
               levels([&](const char* l) { return pct(j.at("verification").at(l).at("intra").at("ap")); }),
               levels([&](const char* l) { return pct(j.at("matching").at(l).at("view")); }),
               levels([&](const char* l) { return pct(j.at("matching").at(l).at("illum")); }),
               levels([&](const char* l) { return pct(j.at("retrieval").at(l).at("mean")); })});
  }
  UprightAgainstOriented(all, md);
  md << "\n" << Sources(rs);
}

// The validation scenes the results were measured on, as a shell brace list
// ("{a,b}"); sets that differ between results are all listed, the first first.
std::string PatchScenes(const std::vector<const Result*>& rs) {
  std::vector<std::string> sets;
  for (const Result* r : rs) {
    std::string set;
    for (const json& s : r->j.value("scenes", json::array())) set += (set.empty() ? "" : ",") + s.get<std::string>();
    if (!set.empty() && std::find(sets.begin(), sets.end(), set) == sets.end()) sets.push_back(set);
  }
  if (sets.empty()) return "SCENE";
  std::string out;
  for (const std::string& set : sets)
    out += (out.empty() ? "" : " or ") + (set.find(',') == std::string::npos ? set : "{" + set + "}");
  return out;
}

void Patches(const std::vector<const Result*>& rs, std::ostringstream& md) {
  md << "## Held-out validation pairs (training scenes held out from every run)\n\n"
        "`geodesc eval patches --data work/scenes/" << PatchScenes(rs) << "/dataset --match-sets 256 --descriptor D "
        "[--model M]`: the prepared patches of the validation scenes (never `eval/`). Positives: two observations of "
        "one SfM track; random negatives: patches of two different tracks; match-set negatives: every other pairing "
        "inside a match set of 64 correspondences of one image pair (the hard, nearby, repetitive negatives GeoDesc "
        "trains on). Tracks exist because SIFT matched them, so these positives are biased towards SIFT-matchable "
        "pairs. FPR95 in % (lower is better), AP and top-1 in % (higher is better). Compact-Dim (t = 0.9) of the "
        "descriptors of these patches: a quick relative reading, not the figure of the compactness section.\n\n";
  const std::vector<std::string> header = {"descriptor", "steps", "FPR95 random", "FPR95 S_patch >= 0.5", "AP random",
                                           "FPR95 within match sets", "top-1 within match sets", "Compact-Dim"};
  md << Row(header) << Rule(header.size());
  const LabelledResults rows = ByDescriptor(rs);
  for (const auto& [label, r] : rows) {
    const json& m = r->j.at("metrics");
    auto pct = [&](const char* key, int digits) { return Fixed(100 * m.at(key).get<double>(), digits); };
    md << Row({label, r->j.contains("model_steps") ? Thousands(r->j.at("model_steps").get<double>()) : "",
               pct("fpr95", 2), pct("fpr95_similar", 2), pct("average_precision", 2), pct("fpr95_matchset", 2),
               pct("matchset_accuracy", 2),
               r->j.contains("compact_dim") ? std::to_string(r->j.at("compact_dim").get<int>()) : ""});
  }
  const json& first = rows.front().second->j;
  md << "\n" << first.at("metrics").value("positives", 0) << " positives and " << first.at("metrics").value("negatives", 0)
     << " random negatives; " << first.at("metrics").value("matchset_negatives", 0) << " match-set negatives from "
     << first.value("match_sets", 0) << " match sets.\n\n"
     << Sources(rs);
}

// One row per descriptor (and model) with its headline figure of every
// benchmark: the ablation beside the paper's Table 2. Float descriptors only,
// SfM without a ratio test (the sections hold the uint8 and ratio variants).
void SideBySide(const std::map<std::string, std::vector<const Result*>>& by_kind, std::ostringstream& md) {
  enum Column { kHp, kPaper, kOxford, kGraf, kHerzjesu, kFountain, kCompact, kTop1, kRatio, kColumns };
  struct Line {
    std::string name;  // the model's configuration name: the order of the learned rows
    std::vector<std::string> cells = std::vector<std::string>(kColumns);
  };
  std::map<std::string, Line> lines;
  auto put = [&](const std::string& label, const json& j, Column c, const std::string& value) {
    if (label.rfind("COLMAP", 0) == 0 || j.value("quantized", false)) return;
    Line& l = lines[label];
    l.name = j.value("model_name", std::string());
    l.cells[c] = value;
  };
  auto each = [&](const char* kind, auto f) {
    auto it = by_kind.find(kind);
    if (it != by_kind.end())
      for (const Result* r : it->second) f(r->j);
  };
  auto pct = [](const json& v, int digits) { return Fixed(100 * v.get<double>(), digits); };
  each("hpatches", [&](const json& j) {
    if (Oriented(j)) return;  // the upright set, the same for every row
    const json& m = j.at("mean");
    put(Label(j), j, kHp, pct(m.at("verification"), 1) + " / " + pct(m.at("matching"), 1) + " / " +
                              pct(m.at("retrieval"), 1));
    put(Label(j), j, kPaper, PublishedHPatches(j));
  });
  each("homography", [&](const json& j) {
    const json& o = j.at("overall");
    put(Label(j), j, kOxford, pct(o.at("matching_score"), 1) + " / " + pct(o.at("recall"), 1));
  });
  each("match", [&](const json& j) { put(Label(j), j, kGraf, Thousands(j.value("correct", 0))); });
  each("sfm", [&](const json& j) {
    const std::string scene = j.value("scene", std::string());
    if (j.value("ratio", 0.0) > 0 || (scene != "herzjesu-P8" && scene != "fountain-P11")) return;
    put(Label(j, "method"), j, scene == "herzjesu-P8" ? kHerzjesu : kFountain,
        Thousands(j.value("sparse_points", 0)) + " (" + std::to_string(j.value("registered_images", 0)) + "/" +
            std::to_string(j.value("images", 0)) + ")");
  });
  each("compactness", [&](const json& j) { put(Label(j), j, kCompact, std::to_string(j.at("compact_dim").get<int>())); });
  each("patches", [&](const json& j) { put(Label(j), j, kTop1, pct(j.at("metrics").at("matchset_accuracy"), 1)); });
  each("ratio", [&](const json& j) {
    if (RatioDescriptor(j) != j.at("baseline").get<std::string>())
      put(RatioLabel(j), j, kRatio, Fixed(j.at("matching_ratio").get<double>(), 2));
  });
  if (lines.empty()) return;
  std::vector<std::pair<std::string, const Line*>> order;
  order.reserve(lines.size());
  for (const auto& [label, line] : lines) order.push_back({label, &line});
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    const int oa = DescriptorOrder(a.first), ob = DescriptorOrder(b.first);
    if (oa != ob) return oa < ob;
    return a.second->name != b.second->name ? a.second->name < b.second->name : a.first < b.first;
  });
  md << "## Every descriptor on every benchmark (the ablation beside the paper's Table 2)\n\n"
        "One row per descriptor and model, float descriptors, from the sections below (which also hold the uint8 "
        "and ratio-test variants): HPatches-format mAP in % (verification / matching / retrieval) on our Oxford-made "
        "set beside the published HPatches figures; Oxford matching score / recall in %; correct matches of graf "
        "1 -> 3 through `geodesc match`; SfM sparse points (registered / images) without a ratio test; Compact-Dim "
        "(t = 0.9) on the evaluation images; match-set top-1 in % on the held-out training scenes; the ratio that "
        "gives SIFT's precision at 0.8.\n\n";
  const std::vector<std::string> header = {"descriptor", "HPatches-format V / M / R", "published HPatches",
                                           "Oxford MS / recall", "graf 1-3 correct", "Herzjesu points",
                                           "Fountain points", "Compact-Dim", "held-out top-1", "matching ratio"};
  md << Row(header) << Rule(header.size());
  for (const auto& [label, line] : order) {
    std::vector<std::string> row = {label};
    row.insert(row.end(), line->cells.begin(), line->cells.end());
    md << Row(row);
  }
  md << "\nThe paper's Table 2 orders the configurations 3 < 2 < 4 < 5 on HPatches (the training steps of "
        "each model: the models table above, the ablation section and models/HISTORY.md).\n\n";
}

// step -> (FPR95, match-set top-1) from a run's log.csv rows that carry validation.
std::map<int, std::pair<double, double>> ValidationRows(const std::string& csv_path) {
  std::ifstream in(csv_path);
  Check(in.good(), csv_path + ": cannot open training log");
  std::map<int, std::pair<double, double>> rows;
  std::string line;
  std::getline(in, line);
  Check(line.rfind("step,", 0) == 0 && line.find("val_fpr95,val_accuracy") != std::string::npos,
        csv_path + ": not a geodesc training log (header " + line + ")");
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (cells.size() < 8 || cells[6].empty() || cells[7].empty()) continue;
    try {
      rows[std::stoi(cells[0])] = {std::stod(cells[6]), std::stod(cells[7])};
    } catch (const std::exception&) {
      throw Error(csv_path + ": malformed row: " + line);
    }
  }
  return rows;
}

void Ablation(const std::vector<std::string>& runs, std::ostringstream& md) {
  struct Run {
    std::string name, batch, loss;
    std::map<int, std::pair<double, double>> val;
  };
  std::vector<Run> rs;
  std::map<int, size_t> reached;  // step -> runs with a validation there
  for (const std::string& dir : runs) {
    std::ifstream in((fs::path(dir) / "config.json").string());
    Check(in.good(), dir + ": no config.json (not a training run folder)");
    json c = json::parse(in, nullptr, false);
    Check(!c.is_discarded(), dir + "/config.json: not JSON");
    Run r{c.value("name", fs::path(dir).filename().string()), c.value("batch", std::string()),
          c.value("loss", std::string()), ValidationRows((fs::path(dir) / "log.csv").string())};
    if (r.loss == "geodesc") {
      std::ostringstream lambda;  // shortest form: 0.2, and config 5b's 0.2 / 64 = 0.003125
      lambda << c.value("lambda", 0.0);
      r.loss = c.value("use_e2", false) ? "E1 + " + lambda.str() + " E2" : "E1";
    }
    else if (r.loss == "hardnet") r.loss = "HardNet, margin " + Fixed(c.value("margin", 1.0), 1);
    for (const auto& [step, v] : r.val) ++reached[step];
    rs.push_back(std::move(r));
  }
  std::vector<int> common;
  for (const auto& [step, n] : reached)
    if (n == rs.size()) common.push_back(step);
  md << "## Ablation (paper Table 2, validation on held-out training scenes)\n\n"
        "Match-set top-1 accuracy within an image pair (in %, higher is better) logged by `geodesc train` "
        "(scripts/train_ablation.sh) on the held-out scenes named in each config, at each step that every run "
        "reached. Equal budget, same data, same seed. (The logs' FPR95 column is not shown: until 2026-12-13 its "
        "negatives were drawn with a biased order that made about a tenth of them real matches; the corrected "
        "figures of each run's final model are in the held-out validation table.)\n\n";
  if (common.empty()) {
    md << "No validation step is common to all runs yet.\n\n";
    return;
  }
  std::vector<std::string> header = {"config", "batches", "loss"};
  for (int step : common) header.push_back("step " + std::to_string(step));
  md << Row(header) << Rule(header.size());
  for (const Run& r : rs) {
    std::vector<std::string> row = {r.name, r.batch, r.loss};
    for (int step : common)
      row.push_back(Fixed(100 * r.val.at(step).second, 2));
    md << Row(row);
  }
  md << "\nValues in %. The paper's Table 2 (HPatches mAP) orders the configurations 3 < 2 < 4 < 5.\n\n";
}

}  // namespace

void ResultsReportOptions::Check() const {
  std::error_code ec;
  geodesc::Check(fs::is_directory(results_dir, ec), results_dir + ": no such results folder");
  geodesc::Check(study_config_defaults.is_null() || study_config_defaults.is_object(),
                 "eval report: the study's configuration defaults must be a JSON object");
}

ResultsReport BuildResultsReport(const ResultsReportOptions& options) {
  options.Check();
  const std::string& results_dir = options.results_dir;
  const std::vector<ReportedModel>& models = options.models;
  std::vector<Result> results;
  ResultsReport report;
  std::vector<std::string> files, plots;
  for (const auto& e : fs::directory_iterator(results_dir)) {
    if (e.path().extension() == ".json") files.push_back(e.path().string());
    if (e.path().extension() == ".png") plots.push_back(e.path().filename().string());
  }
  std::sort(files.begin(), files.end());
  std::sort(plots.begin(), plots.end());
  for (const std::string& f : files) {
    std::ifstream in(f);
    json j = json::parse(in, nullptr, false);
    const std::string name = fs::path(f).filename().string();
    if (j.is_discarded() || !j.is_object()) {
      report.skipped.push_back(name + " (not a JSON object)");
      continue;
    }
    results.push_back({name, std::move(j)});
  }
  std::map<std::string, std::vector<const Result*>> by_kind;
  for (const Result& r : results) {
    const std::string k = Kind(r);
    if (k.empty()) report.skipped.push_back(r.file + " (no \"benchmark\" key)");
    else by_kind[k].push_back(&r);
  }
  std::ostringstream md;
  md << "# Results\n\n"
        "Generated by `geodesc eval report` from the JSON files in [results/](results/); every number comes from a "
        "command of this repository, run on the 2-core development machine (see each section for the command). "
        "Do not edit by hand: re-run the benchmark, then the report.\n\n";
  if (!models.empty()) {
    md << "The GeoDesc rows name their model by the first 8 hex digits of its id (and its configuration name). "
          "Models in the repository:\n\n"
       << Row({"file", "id", "configuration", "training steps", ""}) << Rule(5);
    for (const ReportedModel& m : models)
      md << Row({"`" + m.file + "`", m.id.substr(0, 8), m.name, Thousands(m.steps),
                 m.is_default ? "**the default model**" : ""});
    md << "\n";
  }
  try {
    SideBySide(by_kind, md);
  } catch (const json::exception& e) {
    throw Error(std::string("eval report: a result lacks a field (") + e.what() + ")");
  }
  using Section = void (*)(const std::vector<const Result*>&, std::ostringstream&);
  const std::vector<std::pair<std::string, Section>> sections = {
      {"hpatches", Hpatches}, {"homography", Homography}, {"match", PairMatch},
      {"sfm", Sfm},           {"ratio", Ratio},           {"compactness", Compactness},
      {"patches", Patches}};
  for (const auto& [kind, section] : sections) {
    auto it = by_kind.find(kind);
    if (it == by_kind.end()) continue;
    try {
      section(it->second, md);
      for (const Result* r : it->second) report.used.push_back(r->file);
    } catch (const json::exception& e) {
      throw Error("eval report: a " + kind + " result lacks a field (" + e.what() + ")");
    }
    by_kind.erase(it);
  }
  for (const auto& [kind, rs] : by_kind)
    for (const Result* r : rs) report.skipped.push_back(r->file + " (unknown benchmark \"" + kind + "\")");
  if (!options.runs.empty()) Ablation(options.runs, md);
  if (!options.study_dir.empty()) md << StudyReport(options.study_dir, options.study_config_defaults);
  if (!options.reconstruction_dir.empty()) md << ReconstructionReport(options.reconstruction_dir);
  if (!plots.empty()) {
    md << "## Plots\n\n";
    for (const std::string& p : plots) md << "- [" << p << "](results/" << p << ")\n";
    md << "\n";
  }
  report.markdown = md.str();
  return report;
}

}  // namespace geodesc
