#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "eval_commands.h"
#include "evaluation/ratio_benchmark.h"
#include "extraction_flags.h"
#include "image/image_io.h"
#include "network/model_file.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/line_plot.h"
#include "util/progress.h"

namespace geodesc::cli {
namespace fs = std::filesystem;

void RegisterEvalRatio(CLI::App* eval) {
  struct Args {
    ExtractionFlags flags;
    std::string baseline = "sift", oxford = std::string(GEODESC_SOURCE_DIR) + "/../shared/data/eval/oxford";
    std::vector<std::string> strecha, synthetic, sfm;
    bool no_strecha = false;
    std::string store_in;
    float baseline_ratio = 0.8f;
    RatioBenchmarkOptions options;
    std::string json, plot;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = eval->add_subcommand(
      "ratio", "Ratio criterion (paper §5.1): precision vs ratio threshold; the ratio matching the baseline's");
  args->flags.Add(cmd);
  cmd->add_option("--baseline", args->baseline, "descriptor whose precision at --baseline-ratio is the target")
      ->check(CLI::IsMember({"sift", "rootsift"}))->capture_default_str();
  cmd->add_option("--baseline-ratio", args->baseline_ratio, "the baseline's ratio (Lowe: 0.8)")->capture_default_str();
  cmd->add_option("--data", args->oxford, "Oxford sequences (img1..6.png, H1toNp.xml); '' to skip")->capture_default_str();
  cmd->add_option("--strecha", args->strecha,
                  "Strecha scene folders (images/, gt_dense_cameras/); default: eval/strecha/* next to --data");
  cmd->add_flag("--no-strecha", args->no_strecha, "Oxford pairs only");
  cmd->add_option("--synthetic", args->synthetic,
                  "image folders (or images) whose random warps are a data set of their own (e.g. held-out "
                  "training scenes: ../shared/data/train/SCENE/images)");
  cmd->add_option("--sfm", args->sfm,
                  "prepared training scenes (geodesc prepare --work: sparse/best, dataset/summary.json) whose real "
                  "image pairs are a data set each, correct within --epipolar-px of the SfM cameras' epipolar lines")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--sfm-pairs", args->options.sfm_pairs, "--sfm: pairs per scene, spread from near to wide")
      ->check(CLI::Range(1, 10000))->capture_default_str();
  cmd->add_option("--sfm-min-shared", args->options.sfm_min_shared, "--sfm: 3D points a pair must share")
      ->check(CLI::Range(1, 1000000))->capture_default_str();
  cmd->add_option("--warps", args->options.synthetic_warps, "--synthetic: warps per image")
      ->check(CLI::Range(1, 100))->capture_default_str();
  cmd->add_option("--max-side", args->options.synthetic_max_side, "--synthetic: images scaled to this longer side")
      ->check(CLI::Range(64, 8192))->capture_default_str();
  cmd->add_option("--seed", args->options.synthetic_seed, "--synthetic: seed of the warps")->capture_default_str();
  cmd->add_option("--store-in", args->store_in,
                  "write a copy of the GeoDesc model with the ratio found in its card (matching_ratio), the "
                  "default of match, colmap-export and the Python API; needs --synthetic or --sfm data only "
                  "(--data '')");
  cmd->add_option("--homography-px", args->options.homography_px, "Oxford: correct within this many pixels")
      ->capture_default_str();
  cmd->add_option("--epipolar-px", args->options.epipolar_px, "Strecha, --sfm: correct within this epipolar distance")
      ->capture_default_str();
  cmd->add_option("--json", args->json, "write all figures as JSON");
  cmd->add_option("--plot", args->plot, "write the precision curves as PNG");
  cmd->callback([args] {
    std::error_code ec;
    RatioBenchmarkOptions options = args->options;
    options.oxford_root = args->oxford;
    options.strecha_scenes = args->strecha;
    for (const std::string& s : args->synthetic) {
      std::error_code dir_ec;
      if (fs::is_directory(s, dir_ec)) {
        for (const std::string& p : ListImages(s)) options.synthetic_images.push_back(p);
      } else {
        Check(fs::exists(s, dir_ec), s + ": no such image or folder (--synthetic)");
        options.synthetic_images.push_back(s);
      }
    }
    for (const std::string& dir : args->sfm) {
      const fs::path root(dir), summary = root / "dataset" / "summary.json";
      Check(fs::is_regular_file(summary, ec), dir + ": not a prepared scene (no dataset/summary.json; --sfm)");
      const nlohmann::json j = nlohmann::json::parse(ReadFileText(summary.string()), nullptr, false);
      Check(j.is_object() && j.contains("images_dir") && j["images_dir"].is_string(),
            summary.string() + ": no images_dir");
      Check(fs::is_directory(root / "sparse" / "best", ec), dir + ": no SfM model (sparse/best; --sfm)");
      options.sfm_scenes.push_back({root.lexically_normal().filename().string(), j["images_dir"].get<std::string>(),
                                    (root / "sparse" / "best").string()});
    }
    if (!args->store_in.empty()) {
      Check(args->flags.descriptor == "geodesc", "--store-in needs --descriptor geodesc");
      Check(!options.synthetic_images.empty() || !options.sfm_scenes.empty(),
            "--store-in needs --synthetic images or --sfm scenes to calibrate on");
      Check(args->oxford.empty() && args->strecha.empty(),
            "--store-in calibrates on --synthetic and --sfm data only: pass --data '' (a model's own ratio must "
            "not come from the evaluation sets)");
    }
    if (options.strecha_scenes.empty() && !args->no_strecha && !args->oxford.empty()) {
      const fs::path root = fs::path(args->oxford).parent_path() / "strecha";
      if (fs::is_directory(root, ec))
        for (const auto& e : fs::directory_iterator(root))
          if (fs::is_directory(e.path() / "gt_dense_cameras", ec)) options.strecha_scenes.push_back(e.path().string());
      std::sort(options.strecha_scenes.begin(), options.strecha_scenes.end());
    }
    const std::vector<double> grid = DefaultRatioGrid();
    nlohmann::json j = {{"benchmark", "ratio"}, {"synthetic_images", options.synthetic_images.size()},
                        {"synthetic_warps", options.synthetic_warps}, {"synthetic_seed", options.synthetic_seed},
                        {"sfm_scenes", args->sfm}, {"sfm_pairs", options.sfm_pairs},
                        {"sfm_min_shared", options.sfm_min_shared}, {"baseline", args->baseline}, {"baseline_ratio", args->baseline_ratio},
                        {"homography_px", options.homography_px}, {"epipolar_px", options.epipolar_px},
                        {"quantized", args->flags.quantize}};
    AddDescriptionTo(DescriptionOf(args->flags.ToOptions()), &j);  // the descriptor's; the baseline is plain
    std::map<std::string, std::vector<PrecisionPoint>> overall;
    std::vector<RatioSample> baseline_samples, descriptor_samples;
    for (const std::string& descriptor : {args->baseline, args->flags.descriptor}) {
      ExtractionFlags flags = args->flags;
      flags.descriptor = descriptor;
      if (descriptor == args->baseline) {  // the baseline stays as pipelines use it
        flags.quantize = false;
        flags.domain_pooling = 1;
        flags.frames = "sift";  // SIFT's own frames
        flags.upright = flags.affine_shape = false;
      }
      FeatureExtractor extractor(flags.ToOptions());
      ProgressBar bar("ratio " + descriptor);
      auto samples = CollectRatioBenchmark(
          options, [&](const cv::Mat& gray) { return extractor.Extract(gray); }, bar.callback());
      bar.Finish();
      std::vector<RatioSample> all;
      nlohmann::json sets;
      for (const auto& [name, set] : samples) {
        sets[name] = {{"image_pairs", set.image_pairs}, {"samples", set.samples.size()},
                      {"curve", ToJson(PrecisionCurve(set.samples, grid))}};
        all.insert(all.end(), set.samples.begin(), set.samples.end());
      }
      overall[descriptor] = PrecisionCurve(all, grid);
      (descriptor == args->baseline ? baseline_samples : descriptor_samples) = all;
      j["descriptors"][descriptor] = {{"data_sets", sets}, {"samples", all.size()}, {"curve", ToJson(overall[descriptor])}};
      if (descriptor == "geodesc" && extractor.network()) TagModel(extractor.network()->model(), &j);
    }
    const auto& base = overall[args->baseline];
    const auto& ours = overall[args->flags.descriptor];
    Check(args->baseline_ratio > 0 && args->baseline_ratio <= 1, "--baseline-ratio must be in (0, 1]");
    const PrecisionPoint at_baseline_ratio = PrecisionCurve(baseline_samples, {args->baseline_ratio})[0];
    const double target_precision = at_baseline_ratio.precision;
    const double chosen = RatioForPrecision(ours, target_precision);
    j["baseline_precision"] = target_precision;
    j["matching_ratio"] = chosen;
    // What that ratio buys: correct matches of each at the same precision (the
    // baseline at its own ratio), a whole-image figure of merit with no threshold
    // of its own to tune.
    const size_t base_correct = at_baseline_ratio.correct;
    const size_t our_correct = PrecisionCurve(descriptor_samples, {chosen})[0].correct;
    j["correct_at_baseline_precision"] = {{args->baseline, base_correct}, {args->flags.descriptor, our_correct}};

    std::printf("%-6s %12s %12s\n", "ratio", args->baseline.c_str(), args->flags.descriptor.c_str());
    for (size_t i = 0; i < grid.size(); i += 5)
      std::printf("%-6.2f %12.3f %12.3f\n", grid[i], base[i].precision, ours[i].precision);
    std::printf("%s precision at ratio %.2f: %.3f; %s reaches it at ratio %.3f\n", args->baseline.c_str(),
                args->baseline_ratio, target_precision, args->flags.descriptor.c_str(), chosen);
    std::printf("correct matches at that precision: %s %zu, %s %zu (%.2fx)\n", args->baseline.c_str(), base_correct,
                args->flags.descriptor.c_str(), our_correct,
                static_cast<double>(our_correct) / static_cast<double>(std::max<size_t>(base_correct, 1)));
    if (!args->plot.empty()) {
      std::vector<PlotSeries> series;
      for (const auto& [name, curve] : overall) {
        PlotSeries s{name, {}, {}};
        for (const PrecisionPoint& p : curve) {
          s.x.push_back(p.ratio);
          s.y.push_back(p.precision);
        }
        series.push_back(s);
      }
      PlotOptions po;
      po.title = "Precision = #correct / #putative vs ratio threshold (" + args->flags.descriptor + " at " +
                 cv::format("%.2f", chosen) + " matches " + args->baseline + " at " +
                 cv::format("%.2f", args->baseline_ratio) + ")";
      po.x_label = "ratio threshold";
      po.y_label = "precision";
      std::vector<uchar> png;
      cv::imencode(".png", DrawLinePlot(series, po), png);
      WriteFileAtomic(args->plot, png.data(), png.size());
    }
    if (!args->store_in.empty()) {
      const std::string source = args->flags.model.empty() ? DefaultModelPath() : args->flags.model;
      ModelFile m = ReadModelFile(source);
      std::vector<std::string> folders, sfm;
      for (const std::string& s : args->synthetic) folders.push_back(fs::path(s).lexically_normal().string());
      for (const auto& s : options.sfm_scenes) sfm.push_back(s.name);
      std::string data;
      if (!options.synthetic_images.empty())
        data = "synthetic warps of " + std::to_string(options.synthetic_images.size()) + " images";
      if (!sfm.empty())
        data += (data.empty() ? "" : " and ") + std::string("real pairs of ") + std::to_string(sfm.size()) +
                " SfM scenes";
      m.card["matching_ratio"] = std::round(chosen * 1000.0) / 1000.0;
      m.card["matching_ratio_calibration"] = {
          {"baseline", args->baseline}, {"baseline_ratio", args->baseline_ratio},
          {"baseline_precision", target_precision}, {"quantized", args->flags.quantize},
          {"domain_pooling", args->flags.domain_pooling},
          {"data", data}, {"folders", folders}, {"sfm_scenes", sfm}, {"sfm_pairs", options.sfm_pairs},
          {"sfm_min_shared", options.sfm_min_shared}, {"epipolar_px", options.epipolar_px}, {"warps", options.synthetic_warps}, {"seed", options.synthetic_seed},
          {"max_side", options.synthetic_max_side}, {"homography_px", options.homography_px},
          {"samples", baseline_samples.size()}};
      WriteModelFile(args->store_in, m, m.stored_half);
      j["stored_in"] = args->store_in;
      std::printf("stored matching_ratio %.3f in %s (id %s)\n", m.card["matching_ratio"].get<double>(),
                  args->store_in.c_str(), ReadModelFile(args->store_in).id.c_str());
    }
    if (!args->json.empty()) WriteFileAtomic(args->json, j.dump(1) + "\n");
  });
}

}  // namespace geodesc::cli
