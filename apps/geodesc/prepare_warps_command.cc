#include <filesystem>
#include <iostream>

#include "commands.h"
#include "dataset/warp_pairs.h"
#include "image/image_io.h"
#include "network/model_file.h"
#include "util/error.h"
#include "util/progress.h"

namespace geodesc::cli {

void RegisterPrepareWarps(CLI::App& app) {
  auto o = std::make_shared<WarpPairsOptions>();
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "prepare-warps", "Photos -> random homography warps -> training match sets whose positives the warp gives");
  cmd->add_option("--images", *inputs, "image files or directories (training photos, never eval/)")->required();
  cmd->add_option("--out", *out, "dataset directory (index.bin, patches.bin, crops.bin, match_sets.png, summary.json)")
      ->required();
  cmd->add_option("--name", o->name, "scene name recorded in the dataset")->capture_default_str();
  cmd->add_option("--warps", o->warps_per_image, "warps per photo")->capture_default_str();
  cmd->add_option("--max-side", o->max_side, "photos scaled down to this longer side")->capture_default_str();
  cmd->add_option("--corner-shift", o->warp.max_corner_shift,
                  "perspective: each corner moves by up to this x the shorter side")->capture_default_str();
  // The default is read from the model file when the command runs (prepare's too).
  CLI::Option* window = cmd->add_option("--window-k", o->correspondence.window_k,
                                        "patch window factor k (default: the default model's window_k, as "
                                        "prepare's: 21.2132 for the shipped models/geodesc.gdm)");
  cmd->add_option("--level-blur", o->level_blur, "sample patches at blur level_blur x sigma")->capture_default_str();
  cmd->add_option("--crop-size", o->crop_size, "wide crops for training keypoint frames, pixels a side; 0: none")
      ->capture_default_str();
  cmd->add_option("--crop-span", o->crop_span, "the wide crops' side in patch windows")->capture_default_str();
  cmd->add_option("--max-keypoints", o->detector.max_keypoints, "SIFT keypoint budget per image")
      ->capture_default_str();
  cmd->add_option("--max-pair-matches", o->max_pair_matches, "keep a random subset of this many per warp")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "warp seed")->capture_default_str();
  cmd->callback([o, inputs, out, window] {
    if (window->count() == 0) o->correspondence.window_k = DefaultModelWindowK();
    for (const std::string& in : *inputs) {
      if (std::filesystem::is_directory(in)) {
        for (const std::string& f : ListImages(in)) o->images.push_back(f);
      } else {
        Check(std::filesystem::exists(in), in + ": no such image or directory");
        o->images.push_back(in);
      }
    }
    ProgressBar bar("warps");
    WarpPairs pairs = MakeWarpPairs(*o, bar.callback());
    bar.Finish();
    WriteWarpPairs(pairs, *out);
    std::cout << pairs.summary.dump(2) << std::endl;
  });
}

}  // namespace geodesc::cli
