#include "extraction_flags.h"

#include <limits>
#include <tuple>

#include "features/feature_file.h"
#include "image/image_io.h"
#include "matching/torch/device_neighbours.h"
#include "network/model_file.h"
#include "util/error.h"
#include "util/process_threads.h"

namespace geodesc::cli {

void ExtractionFlags::Add(CLI::App* cmd, bool with_quantize) {
  cmd->add_option("--descriptor", descriptor, "geodesc | sift | rootsift | dspsift | tfeat")
      ->check(CLI::IsMember({"geodesc", "sift", "rootsift", "dspsift", "tfeat"}))->capture_default_str();
  cmd->add_option("--model", model, kModelHelp);
  cmd->add_option("--max-keypoints", max_keypoints, "keypoint budget, largest first (0: none, -1: all)")
      ->capture_default_str();
  cmd->add_option("--keep-by", keep_by,
                  "which keypoints the budget keeps: scale (largest first, the reference) | response "
                  "(strongest DoG peaks)")
      ->check(CLI::IsMember({"scale", "response"}))->capture_default_str();
  cmd->add_option("--contrast-threshold", contrast_threshold,
                  "SIFT contrast threshold as OpenCV takes it (divided by 3 layers: 0.0067 is the reference's, "
                  "0.02 COLMAP's peak threshold)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  frames_given = cmd->add_option("--frames", frames,
                  "each keypoint's patch frame: default (ours-affnet for geodesc, chosen on the validation scenes; "
                  "sift for the other descriptors; the commands that feed a reconstruction default to sift, chosen "
                  "by camera accuracy) | sift (its orientation, a circle) | upright (angle 0) | baumberg "
                  "(Baumberg's affine shape iteration, as COLMAP's estimate_affine_shape) | orinet (OriNet's "
                  "orientation) | affnet (AffNet's affine shape, SIFT's orientation) | affnet+orinet (both, as their "
                  "authors apply them), the published weights from GEODESC_FRAME_WEIGHTS or ../shared/models | "
                  "ours-orinet, ours-affnet, ours (the same with the project's own networks, trained from SfM "
                  "geometry: models/frames/ or GEODESC_OWN_FRAME_WEIGHTS); other than sift and upright: geodesc, "
                  "tfeat (docs/FRAMES.md)")
      ->check(CLI::IsMember({"default", "sift", "upright", "baumberg", "orinet", "affnet", "affnet+orinet",
                             "ours-orinet", "ours-affnet", "ours"}))
      ->capture_default_str();
  cmd->add_flag("--upright", upright, "the same as --frames upright");
  cmd->add_flag("--affine-shape", affine_shape, "the same as --frames baumberg");
  cmd->add_option("--domain-pooling", domain_pooling,
                  "geodesc, tfeat: each descriptor the renormalised mean over this many windows around the "
                  "detected one, their sigmas --pooling-step apart (log2) (domain-size pooling, as DSP-SIFT; N times the network's work; "
                  "1: off)")
      ->capture_default_str();  // the range is DomainPoolingOptions::Check's, in geodesc's one-line form
  cmd->add_option("--pooling-step", pooling_step, "--domain-pooling: log2 of the ratio between neighbouring windows")
      ->capture_default_str();
  cmd->add_option("--tile-detection", tile_detection_mp,
                  "detect keypoints in tiles on images above this many megapixels, to bound memory "
                  "(0: never; see docs/PERFORMANCE.md)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  if (with_quantize) cmd->add_flag("--quantize", quantize, "store uint8 descriptors");
  cmd->add_option("--dims", dims,
                  "GeoDesc: project onto this many PCA directions, renormalised (64, 32; 0: all 128; the PCA "
                  "is --pca or the model's side file MODEL.pca, written by geodesc train-pca)")
      ->check(CLI::Range(0, 128))->capture_default_str();
  cmd->add_option("--pca", pca, "the PCA file for --dims (default: the model file's path with .pca)");
  cmd->add_option("--max-image-pixels", max_image_pixels,
                  "refuse images of more pixels than this, read from the file's header before decoding (JPEG, "
                  "PNG, BMP, PNM, WebP; after decoding for the rest), so that time and memory stay bounded")
      ->check(CLI::Range(int64_t{1}, std::numeric_limits<int64_t>::max()))->capture_default_str();
  cmd->add_option("--batch-size", batch_size, "network batch size")->check(CLI::Range(1, 65536))
      ->capture_default_str();
  cmd->add_option("--threads", threads,
                  "CPU threads of this process (0: all cores; 1 per process when several share a machine, "
                  "e.g. Slurm's --cpus-per-task)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--device", device,
                  "where the network and matching run: auto | cpu | cuda (auto: a CUDA GPU if there is one)")
      ->check(CLI::IsMember({"auto", "cpu", "cuda"}))->capture_default_str();
  cmd->add_option("--precision", precision,
                  "network arithmetic: auto | fp32 | bf16 (auto: bf16 on a CPU with AVX512_BF16, else fp32; "
                  "int8 is not available; see docs/PERFORMANCE.md)")
      ->check(CLI::IsMember({"auto", "fp32", "bf16", "int8"}));
}

void ExtractionFlags::AddViewSynthesis(CLI::App* cmd) {
  cmd->add_flag("--view-synthesis", view_synthesis,
                "extreme viewpoints (ASIFT): also detect and describe in 17 synthetic views (tilts sqrt 2, 2, "
                "2 sqrt 2; rotations every 72/t degrees) and add their keypoints, mapped back into the image and "
                "without duplicates of the ones already there (docs/BEYOND_THE_PAPER.md); several times slower");
  cmd->add_option("--vs-keypoints", views.max_keypoints_per_view, "--view-synthesis: keypoint budget per view")
      ->check(CLI::Range(16, 1 << 20))->capture_default_str();
}

ExtractionOptions ExtractionFlags::ToOptions() const {
  ExtractionOptions o;
  o.kind = ParseDescriptorKind(descriptor);
  o.model_path = model;
  o.detector.max_keypoints = max_keypoints;
  o.detector.selection = ParseKeypointSelection(keep_by);
  o.detector.contrast_threshold = contrast_threshold;
  o.detector.tile_above_megapixels = tile_detection_mp;
  o.quantize = quantize;
  o.dims = dims;
  o.pca_path = pca;
  o.max_image_pixels = max_image_pixels;
  o.frames.method = ParseFrameMethod(frames);
  for (auto [alias, given, method] : {std::tuple{"--upright", upright, FrameMethod::kUpright},
                                      std::tuple{"--affine-shape", affine_shape, FrameMethod::kBaumberg}}) {
    if (!given) continue;
    Check(frames_given == nullptr || frames_given->count() == 0 || o.frames.method == method,
          std::string(alias) + " is --frames " + FrameMethodName(method) + ", and --frames " + frames + " was given");
    o.frames.method = method;
  }
  Check(!(upright && affine_shape), "--upright and --affine-shape are two --frames values; give one");
  o.pooling.sizes = domain_pooling;
  o.pooling.step_log2 = pooling_step;
  o.view_synthesis = view_synthesis;
  o.views = views;
  o.network.batch_size = batch_size;
  o.network.threads = threads;
  // The OpenMP and OpenCV pools are the process's, not the options': capped here,
  // where every extracting command turns its flags into options.
  LimitProcessThreads(threads);
  o.network.device = ParseDevice(device);
  if (!precision.empty()) o.network.precision = ParsePrecision(precision);
  return o;
}

void RatioFlags::Add(CLI::App* cmd, const std::string& help, bool with_off) {
  given = cmd->add_option("--ratio", threshold, help + "; a threshold in (0, 1)");
  if (with_off) cmd->add_flag("--no-ratio", off, "switch the ratio test off (mutual nearest neighbours only)");
}

RatioTestOptions RatioFlags::ToOptions() const {
  RatioTestOptions o;
  if (given && given->count() > 0) o.threshold = threshold;
  o.off = off;
  o.Check();
  return o;
}

NeighbourSearch ExtractionFlags::MatchingSearch() const { return NeighbourSearchFor(ParseDevice(device)); }

FeatureSet LoadOrExtract(const std::string& path, const ExtractionFlags& flags,
                         std::unique_ptr<FeatureExtractor>* extractor) {
  if (IsFeatureFile(path)) {
    FeatureSet f = ReadFeatureFile(path);
    // Feature files are matched as extracted: a --dims they were not made with would be ignored.
    Check(flags.dims == 0 || f.descriptors.empty() || f.descriptors.cols == flags.dims,
          path + ": holds " + std::to_string(f.descriptors.cols) + "-d descriptors, not --dims " +
              std::to_string(flags.dims) + " (extract the images with --dims instead)");
    // An explicit --model must be the one that made the file.
    if (!flags.model.empty() && f.kind == DescriptorKind::kGeoDesc) {
      const ModelFile m = ReadModelFile(flags.model);
      Check(f.model_id == m.id, path + ": made by model " + f.model_id + ", not by --model " + flags.model +
                                    " (" + m.id + ")");
      f.model_ratio = m.matching_ratio();
    } else if (f.kind == DescriptorKind::kGeoDesc) {
      // Feature files do not store the ratio: the shipped model's, if it made them.
      const std::string shipped = DefaultModelPath();
      if (!shipped.empty()) {
        const ModelFile m = ReadModelFile(shipped);
        if (m.id == f.model_id) f.model_ratio = m.matching_ratio();
      }
    }
    return f;
  }
  cv::Mat gray = LoadGrayImage(path, 16, flags.max_image_pixels);
  if (!*extractor) *extractor = std::make_unique<FeatureExtractor>(flags.ToOptions());
  return (*extractor)->Extract(gray);
}

}  // namespace geodesc::cli
