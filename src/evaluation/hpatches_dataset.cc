#include "evaluation/hpatches_dataset.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "matching/match_visualization.h"
#include "util/error.h"

namespace geodesc {
namespace fs = std::filesystem;

const std::vector<std::string>& HPatchesImageTypes() {
  static const std::vector<std::string> types = {"ref", "e1", "e2", "e3", "e4", "e5", "h1", "h2",
                                                 "h3",  "h4", "h5", "t1", "t2", "t3", "t4", "t5"};
  return types;
}

int HPatchesImageIndex(char level, int target) {
  if (target == 0) return 0;
  Check(target >= 1 && target <= 5, "HPatches target must be 0..5");
  int base = level == 'e' ? 0 : level == 'h' ? 5 : level == 't' ? 10 : -1;
  Check(base >= 0, std::string("HPatches level must be e, h or t, not ") + level);
  return base + target;
}

cv::Mat HPatchesSequence::Patch(int type, size_t k) const {
  int y = static_cast<int>(k) * kHPatchesPatchSize;
  return images[static_cast<size_t>(type)].rowRange(y, y + kHPatchesPatchSize);
}

std::vector<std::string> ListHPatchesSequences(const std::string& root) {
  std::error_code ec;
  Check(fs::is_directory(root, ec), root + ": no such directory (expected HPatches sequence folders)");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_directory() && fs::exists(e.path() / "ref.png")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  Check(!names.empty(), root + ": no HPatches sequences (folders with ref.png, e1..t5.png)");
  return names;
}

HPatchesSequence ReadHPatchesSequence(const std::string& dir) {
  HPatchesSequence seq;
  seq.name = fs::path(dir).filename().string();
  if (seq.name.empty()) seq.name = fs::path(dir).parent_path().filename().string();
  for (const std::string& type : HPatchesImageTypes()) {
    std::string path = (fs::path(dir) / (type + ".png")).string();
    Check(fs::exists(path), path + ": missing (an HPatches sequence has ref, e1..e5, h1..h5, t1..t5 .png)");
    cv::Mat im = cv::imread(path, cv::IMREAD_GRAYSCALE);
    Check(!im.empty(), path + ": not a readable image");
    Check(im.cols == kHPatchesPatchSize,
          path + ": width " + std::to_string(im.cols) + ", HPatches patches are 65 px wide");
    Check(im.rows > 0 && im.rows % kHPatchesPatchSize == 0,
          path + ": height " + std::to_string(im.rows) + " is not a multiple of 65");
    if (!seq.images.empty())
      Check(im.rows == seq.images[0].rows, path + ": " + std::to_string(im.rows / kHPatchesPatchSize) +
                                               " patches, ref.png has " + std::to_string(seq.size()));
    seq.images.push_back(im);
  }
  return seq;
}

void WriteHPatchesSequence(const std::string& dir, const HPatchesSequence& seq) {
  Check(seq.images.size() == static_cast<size_t>(kHPatchesImageCount), seq.name + ": needs 16 patch images");
  std::error_code ec;
  fs::create_directories(dir, ec);
  Check(fs::is_directory(dir), dir + ": cannot create the directory");
  for (size_t i = 0; i < seq.images.size(); ++i) {
    std::string path = (fs::path(dir) / (HPatchesImageTypes()[i] + ".png")).string();
    WriteImageAtomic(path, seq.images[i]);
  }
}

namespace {

// The 40 test sequences of the official splits a, b, c (hpatches-benchmark
// utils/splits.json); full, illum and view are all, i_* and v_* sequences.
const char* const kSplitA[] = {
    "i_ajuntament", "i_resort", "i_table", "i_troulos", "i_bologna", "i_lionnight", "i_porta", "i_zion",
    "i_brooklyn", "i_fruits", "i_books", "i_bridger", "i_whitebuilding", "i_kurhaus", "i_salon", "i_autannes",
    "i_tools", "i_santuario", "i_fog", "i_nijmegen", "v_courses", "v_coffeehouse", "v_abstract", "v_feast",
    "v_woman", "v_talent", "v_tabletop", "v_bees", "v_strand", "v_fest", "v_yard", "v_underground",
    "v_azzola", "v_eastsouth", "v_yuri", "v_soldiers", "v_man", "v_pomegranate", "v_birdwoman", "v_busstop"};
const char* const kSplitB[] = {
    "i_fruits", "i_melon", "i_castle", "i_resort", "i_chestnuts", "i_kions", "i_kurhaus", "i_autannes",
    "i_duda", "i_partyfood", "i_ski", "i_dome", "i_greenhouse", "i_pencils", "i_porta", "i_lionday",
    "i_school", "i_bridger", "i_village", "i_fog", "v_astronautis", "v_bip", "v_charing", "v_woman",
    "v_feast", "v_yard", "v_churchill", "v_graffiti", "v_london", "v_sunseason", "v_posters", "v_bees",
    "v_apprentices", "v_birdwoman", "v_colors", "v_laptop", "v_there", "v_adam", "v_underground", "v_war"};
const char* const kSplitC[] = {
    "i_ski", "i_table", "i_troulos", "i_melon", "i_tools", "i_kions", "i_londonbridge", "i_nijmegen",
    "i_boutique", "i_parking", "i_steps", "i_fog", "i_leuven", "i_dc", "i_partyfood", "i_pool",
    "i_castle", "i_bologna", "i_smurf", "i_crownnight", "v_azzola", "v_tempera", "v_machines", "v_coffeehouse",
    "v_graffiti", "v_artisans", "v_maskedman", "v_talent", "v_bees", "v_dirtywall", "v_blueprint", "v_war",
    "v_adam", "v_pomegranate", "v_busstop", "v_weapons", "v_gardens", "v_feast", "v_man", "v_wounded"};

}  // namespace

std::vector<std::string> HPatchesSplit(const std::string& split, const std::vector<std::string>& available) {
  std::vector<std::string> out;
  auto keep_if = [&](auto pred) {
    for (const std::string& s : available)
      if (pred(s)) out.push_back(s);
  };
  if (split == "full") {
    out = available;
  } else if (split == "illum") {
    keep_if([](const std::string& s) { return s.rfind("i_", 0) == 0; });
  } else if (split == "view") {
    keep_if([](const std::string& s) { return s.rfind("v_", 0) == 0; });
  } else if (split == "a" || split == "b" || split == "c") {
    const char* const* list = split == "a" ? kSplitA : split == "b" ? kSplitB : kSplitC;
    std::set<std::string> test(list, list + 40);
    keep_if([&](const std::string& s) { return test.count(s) > 0; });
  } else {
    throw Error("unknown HPatches split '" + split + "' (full, a, b, c, illum, view)");
  }
  Check(!out.empty(), "HPatches split '" + split + "': none of its test sequences is in the data");
  return out;
}

}  // namespace geodesc
