#include <fstream>
#include <iostream>

#include "commands.h"
#include "extraction_flags.h"
#include "features/feature_file.h"
#include "image/image_io.h"
#include "matching/homography_io.h"
#include "matching/match_visualization.h"
#include "describe/view_synthesis.h"
#include "matching/pair_matcher.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc::cli {

void RegisterMatch(CLI::App& app) {
  struct Args {
    ExtractionFlags flags;
    RatioFlags ratio;
    bool no_mutual = false;
    std::string geometry = "fundamental", viz, json, gt_homography, image_a, image_b;
    MatchDrawingOptions drawing;
    double threshold = 4.0, gt_threshold = 3.0;
    bool view_synthesis = false;
    ViewSynthesisOptions views;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("match", "Match two images (or two .gdf feature files)");
  args->flags.Add(cmd);
  args->ratio.Add(cmd, "ratio test threshold (default: the GeoDesc model's calibrated ratio, 0.89 for a model "
                       "without one; 0.8 for the others)");
  cmd->add_flag("--no-mutual", args->no_mutual, "switch the mutual nearest-neighbour check off");
  cmd->add_option("--geometry", args->geometry, "fundamental | homography")
      ->check(CLI::IsMember({"fundamental", "homography"}))->capture_default_str();
  cmd->add_option("--threshold", args->threshold, "RANSAC inlier threshold, pixels")->capture_default_str();
  cmd->add_option("--viz", args->viz, "write a PNG of the matches (a spread subset of the inliers)");
  cmd->add_option("--viz-lines", args->drawing.max_lines, "inlier lines in the --viz picture (0: all)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_flag("--viz-all", args->drawing.all_matches,
                "draw every match in --viz: inliers, and the outliers apart below them");
  cmd->add_option("--json", args->json, "write counts and matches as JSON");
  cmd->add_option("--gt-homography", args->gt_homography,
                  "ground-truth homography A->B: also count correct matches");
  cmd->add_option("--gt-threshold", args->gt_threshold, "pixel error for a correct match")->capture_default_str();
  cmd->add_flag("--view-synthesis", args->view_synthesis,
                "extreme viewpoints (ASIFT/MODS): if the plain match verifies fewer than --vs-min-inliers, match "
                "again over 17 simulated tilts and rotations of each image (images only, not feature files)");
  cmd->add_option("--vs-min-inliers", args->views.min_inliers,
                  "--view-synthesis: synthesise only below this many verified inliers (0: always)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--vs-keypoints", args->views.max_keypoints_per_view, "--view-synthesis: keypoint budget per view")
      ->check(CLI::Range(16, 1 << 20))->capture_default_str();
  cmd->add_option("A", args->image_a, "first image or feature file")->required();
  cmd->add_option("B", args->image_b, "second image or feature file")->required();
  cmd->callback([args] {
    // The outputs are checked before the work, which may be long (--view-synthesis).
    Check(args->viz.empty() || (!IsFeatureFile(args->image_a) && !IsFeatureFile(args->image_b)),
          "--viz needs the images, not feature files");
    for (const std::string& out : {args->json, args->viz})
      if (!out.empty()) CheckCanWrite(out);
    const RatioTestOptions ratio = args->ratio.ToOptions();  // a bad --ratio fails before any work
    std::unique_ptr<FeatureExtractor> extractor;
    FeatureSet a, b;
    if (args->view_synthesis) {
      Check(!IsFeatureFile(args->image_a) && !IsFeatureFile(args->image_b),
            "--view-synthesis needs the images, not feature files");
    } else {
      a = LoadOrExtract(args->image_a, args->flags, &extractor);
      b = LoadOrExtract(args->image_b, args->flags, &extractor);
      CheckComparable(a, b, args->image_a, args->image_b);
    }
    PairMatchOptions options;
    const float default_ratio = args->view_synthesis ? DefaultMatchingRatio(args->flags.ToOptions()) : DefaultRatio(a);
    options.matching.ratio = ratio.Resolve(default_ratio);
    options.matching.mutual = !args->no_mutual;
    options.matching.neighbour_search = args->flags.MatchingSearch();
    options.verification.model = ParseGeometryModel(args->geometry);
    options.verification.threshold_px = args->threshold;
    PairMatchResult result;
    nlohmann::json synthesis;
    if (args->view_synthesis) {
      const int64_t max_pixels = args->flags.max_image_pixels;
      ViewSynthesisResult v = MatchWithViewSynthesis(LoadGrayImage(args->image_a, 16, max_pixels),
                                                     LoadGrayImage(args->image_b, 16, max_pixels),
                                                     args->flags.ToOptions(), options, args->views);
      a = std::move(v.a);
      b = std::move(v.b);
      result.putative = std::move(v.putative);
      result.verification = std::move(v.verification);
      synthesis = {{"synthesised", v.synthesised}, {"plain_inliers", v.plain_inliers}, {"views_a", v.views_a},
                   {"views_b", v.views_b}, {"min_inliers", args->views.min_inliers},
                   {"keypoints_per_view", args->views.max_keypoints_per_view}, {"seconds_plain", v.seconds_plain},
                   {"seconds_views", v.seconds_views}};
    } else {
      result = MatchFeatureSets(a, b, options);
    }
    nlohmann::json json = PairMatchToJson(a, b, result);
    json["image_a"] = args->image_a;  // as given: an image or a feature file
    json["image_b"] = args->image_b;
    if (args->view_synthesis) json["view_synthesis"] = synthesis;
    json["ratio"] = options.matching.ratio;
    json["mutual"] = options.matching.mutual;
    json["dims"] = a.descriptors.cols;
    AddDescriptionTo(a.description, &json);  // the features', which may come from files
    json["geometry"] = args->geometry;
    if (extractor && extractor->network())
      json["model_name"] = extractor->network()->model().name();
    std::cout << "keypoints " << a.size() << " / " << b.size() << ", putative " << result.num_putative()
              << ", inliers " << result.num_inliers();
    if (!args->gt_homography.empty()) {
      cv::Mat H = ReadHomography(args->gt_homography);
      size_t correct = 0, correct_inliers = 0;
      for (size_t i = 0; i < result.putative.size(); ++i) {
        const Keypoint& ka = a.keypoints[result.putative[i].a];
        const Keypoint& kb = b.keypoints[result.putative[i].b];
        cv::Point2d p = ApplyHomography(H, ka.x, ka.y);
        if (std::hypot(p.x - kb.x, p.y - kb.y) <= args->gt_threshold) {
          ++correct;
          correct_inliers += result.verification.inlier[i];
        }
      }
      json["correct"] = correct;
      json["correct_inliers"] = correct_inliers;
      // The fitted homography against the true one: mean distance of image A's corners.
      if (!result.verification.model.empty() && options.verification.model == GeometryModel::kHomography) {
        double err = 0;
        const double w = a.image_width - 1.0, h = a.image_height - 1.0;
        for (const cv::Point2d& c : std::vector<cv::Point2d>{{0, 0}, {w, 0}, {w, h}, {0, h}}) {
          const cv::Point2d t = ApplyHomography(H, c.x, c.y), e = ApplyHomography(result.verification.model, c.x, c.y);
          err += std::hypot(t.x - e.x, t.y - e.y) / 4;
        }
        json["corner_error_px"] = err;
        std::cout << ", corner error " << err << " px";
      }
      json["gt_threshold_px"] = args->gt_threshold;
      std::cout << ", correct (GT H, " << args->gt_threshold << " px) " << correct;
    }
    std::string caption = std::string(DescriptorKindName(a.kind)) + ": " + std::to_string(result.num_inliers()) +
                          " inliers / " + std::to_string(result.num_putative()) + " putative";
    if (json.contains("correct")) caption += ", " + std::to_string(json["correct"].get<size_t>()) + " correct";
    std::cout << std::endl;
    if (!args->json.empty()) {
      WriteFileAtomic(args->json, json.dump(1) + "\n");
      std::cout << "wrote " << args->json << std::endl;
    }
    if (!args->viz.empty()) {
      args->drawing.caption = caption;
      const int64_t max_pixels = args->flags.max_image_pixels;
      WriteImageAtomic(args->viz, DrawMatches(LoadColorImage(args->image_a, max_pixels), a.keypoints,
                                              LoadColorImage(args->image_b, max_pixels),
                                              b.keypoints, result.putative, result.verification.inlier, args->drawing));
      std::cout << "wrote " << args->viz << std::endl;
    }
  });
}

}  // namespace geodesc::cli
