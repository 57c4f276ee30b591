#include <iostream>

#include "commands.h"
#include "pipeline/prepare_scene.h"

namespace geodesc::cli {

void RegisterPrepare(CLI::App& app) {
  auto o = std::make_shared<PrepareOptions>();
  CLI::App* cmd = app.add_subcommand("prepare", "Photo collection -> SfM -> geometry-annotated training match sets");
  cmd->add_option("--images", o->images, "image directory")->required();
  cmd->add_option("--work", o->work, "work directory (resumable)")->required();
  cmd->add_option("--sparse", o->sparse, "use this COLMAP sparse model (bin or txt) instead of running SfM");
  cmd->add_option("--name", o->name, "scene name (default: the image directory's parent)");
  cmd->add_option("--pairs", o->pairs, "exhaustive | sequential:N | auto | FILE")->capture_default_str();
  cmd->add_option("--max-keypoints", o->detector.max_keypoints, "SIFT keypoint budget")->capture_default_str();
  cmd->add_option("--window-k", o->window_k,
                  "patch window factor k (default: the default model's window_k, as its training data was cut: "
                  "21.2132 for the shipped models/geodesc.gdm)");
  cmd->add_option("--level-blur", o->level_blur,
                  "sample patches from the scale-space level of blur level_blur x sigma (0.5: the reference's "
                  "half_sigma, sharper)")
      ->check(CLI::Range(0.01, 4.0))->capture_default_str();
  cmd->add_option("--crop-size", o->crop_size,
                  "wide crops for training keypoint frames (crops.bin), pixels a side; 0: none")
      ->capture_default_str();
  cmd->add_option("--crop-span", o->crop_span,
                  "the wide crops' side in patch windows (sqrt 2: the window turned any way fits)")
      ->capture_default_str();
  cmd->add_option("--max-reprojection", o->max_reprojection_px, "drop observations above this error, px")
      ->capture_default_str();
  cmd->add_flag("--force", o->force, "rebuild the dataset files even if present");
  cmd->callback([o] {
    o->log = [](const std::string& m) { std::cerr << m << std::endl; };
    nlohmann::json summary = PrepareScene(*o);
    std::cout << summary.dump(2) << std::endl;
  });
}

}  // namespace geodesc::cli
