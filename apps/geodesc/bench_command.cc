// geodesc bench speed | match | extract: speed benchmarks that print ratios
// against baselines run in the same process, interleaved with the measured
// code, as medians of repeats (this machine's cores are shared and noisy).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <opencv2/features2d.hpp>
#include <random>
#include <thread>
#include <unistd.h>

#include "colmap/subprocess.h"
#include "commands.h"
#include "describe/feature_extractor.h"
#include "describe/pipelined_extraction.h"
#include "describe/sift_descriptor.h"
#include "extraction_flags.h"
#include "frames/frame_estimator.h"
#include "features/feature_file.h"
#include "image/image_io.h"
#include "matching/block_product.h"
#include "matching/matcher.h"
#include "matching/torch/device_neighbours.h"
#include "network/descriptor_network.h"
#include "training/step_benchmark.h"
#include "util/cpu_features.h"
#include "util/error.h"
#include "util/timer.h"
#include "util/statistics.h"

namespace geodesc::cli {
namespace fs = std::filesystem;

namespace {

// Unit descriptors and a noisy copy of them (a known nearest neighbour each).
std::pair<cv::Mat, cv::Mat> SyntheticDescriptorPair(int n, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat a(n, 128, CV_32F), noise(n, 128, CV_32F);
  rng.fill(a, cv::RNG::NORMAL, 0, 1);
  rng.fill(noise, cv::RNG::NORMAL, 0, 0.3);
  cv::Mat b = a + noise;
  for (int i = 0; i < n; ++i) {
    a.row(i) /= cv::norm(a.row(i));
    b.row(i) /= cv::norm(b.row(i));
  }
  return {a, b};
}

// OpenCV's brute force: knnMatch k = 2 in both directions, then the same
// mutual check and ratio test as ours.
std::vector<Match> OpenCvMutualRatio(const cv::Mat& a, const cv::Mat& b, float ratio) {
  cv::BFMatcher bf(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> ab, ba;
  bf.knnMatch(a, b, ab, 2);
  bf.knnMatch(b, a, ba, 2);
  std::vector<Match> out;
  for (const auto& m : ab) {
    if (m.empty()) continue;
    const cv::DMatch& best = m[0];
    if (ba[static_cast<size_t>(best.trainIdx)].empty() || ba[static_cast<size_t>(best.trainIdx)][0].trainIdx != best.queryIdx) continue;
    if (m.size() > 1 && best.distance > ratio * m[1].distance) continue;
    out.push_back({static_cast<uint32_t>(best.queryIdx), static_cast<uint32_t>(best.trainIdx), best.distance});
  }
  return out;
}

double MinCosine(const cv::Mat& a, const cv::Mat& b, double* mean) {
  double lo = 1, sum = 0;
  for (int i = 0; i < a.rows; ++i) {
    double c = a.row(i).dot(b.row(i));
    lo = std::min(lo, c);
    sum += c;
  }
  if (mean) *mean = a.rows ? sum / a.rows : 1;
  return lo;
}

// COLMAP's own CPU SIFT extraction of one image (reference §4), wall time of
// the process; 0 if colmap is not installed.
double ColmapExtractionSeconds(const std::string& image, int max_features, int threads, std::string* note) {
  std::string colmap = colmap::FindExecutable("colmap");
  if (colmap.empty()) {
    *note = "colmap not found";
    return 0;
  }
  fs::path dir = fs::temp_directory_path() / ("geodesc-bench-colmap-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "images");
  fs::path img = fs::absolute(image);
  fs::create_symlink(img, dir / "images" / img.filename());
  colmap::ProcessOptions po;
  po.environment = {{"QT_QPA_PLATFORM", "offscreen"}};
  Timer timer;
  colmap::ProcessStatus st = colmap::RunProcess(
      {colmap, "feature_extractor", "--database_path", (dir / "db.db").string(), "--image_path",
       (dir / "images").string(), "--SiftExtraction.use_gpu", "0", "--SiftExtraction.max_num_features",
       std::to_string(max_features), "--SiftExtraction.num_threads", std::to_string(threads)},
      (dir / "log.txt").string(), po);
  double seconds = timer.Seconds();
  if (!st.ok()) *note = "colmap feature_extractor failed: " + st.Describe() + " (log " + (dir / "log.txt").string() + ")";
  else fs::remove_all(dir);
  return st.ok() ? seconds : 0;
}

void RegisterSpeed(CLI::App* bench) {
  struct Args {
    std::string image, model, precision;
    int keypoints = 10000, repeat = 3, batch_size = 512, threads = 0;
    bool colmap = true;
  };
  auto args = std::make_shared<Args>();
  CLI::App* speed = bench->add_subcommand("speed", "Per-stage extraction times on one image, inference against "
                                                   "the GEMM ceiling, extraction against OpenCV SIFT and COLMAP");
  speed->add_option("IMAGE", args->image, "image")->required();
  speed->add_option("--model", args->model, "model file (default: shipped, else random weights)");
  speed->add_option("--keypoints", args->keypoints, "keypoint budget")->capture_default_str();
  speed->add_option("--repeat", args->repeat, "repeats (median reported)")->capture_default_str();
  speed->add_option("--batch-size", args->batch_size, "network batch size")->capture_default_str();
  speed->add_option("--threads", args->threads, "CPU threads (0: all cores)")->capture_default_str();
  speed->add_option("--precision", args->precision, "precision of the 'extraction' total (default: auto)")
      ->check(CLI::IsMember({"auto", "fp32", "bf16"}));
  speed->add_flag("!--no-colmap", args->colmap, "skip the COLMAP feature_extractor baseline");
  speed->callback([args] {
    cv::Mat gray = LoadGrayImage(args->image);
    std::string path = args->model.empty() ? DefaultModelPath() : args->model;
    ModelFile model = path.empty() ? RandomL2NetModel(0, kPaperWindowK) : LoadModel(path);
    NetworkOptions base;
    base.batch_size = args->batch_size;
    base.threads = args->threads;
    if (!args->precision.empty()) base.precision = ParsePrecision(args->precision);
    // The variants of the same network, run interleaved on the same patches.
    struct Variant {
      std::string name;
      NetworkOptions options;
      std::unique_ptr<DescriptorNetwork> net;
      std::vector<double> seconds;
      cv::Mat desc;
    };
    std::vector<Variant> variants;
    auto add = [&](const std::string& name, bool optimize, Precision p) {
      NetworkOptions o = base;
      o.optimize = optimize;
      o.precision = p;
      variants.push_back({name, o, std::make_unique<DescriptorNetwork>(model, o), {}, {}});
    };
    add("functional fp32 (reference)", false, Precision::kFp32);
    add("optimised fp32", true, Precision::kFp32);
    const DescriptorNetwork& reference = *variants[0].net;
    // bf16 only where it runs: a CPU without oneDNN's bf16 kernels measures fp32 and says why.
    const std::string bf16_skipped = reference.on_gpu() ? "" : Bf16Unavailable(HostCpu());
    if (bf16_skipped.empty()) add("bf16", true, Precision::kBf16);
    Check(bf16_skipped.empty() || base.precision != Precision::kBf16, bf16_skipped);
    size_t chosen = ResolvePrecision(base.precision, reference.on_gpu()) == Precision::kBf16 ? 2 : 1;
    SiftDetectorOptions detector;
    detector.max_keypoints = args->keypoints;
    std::vector<double> t_detect, t_pyramid, t_crop, t_crop_scalar, t_match, t_sift_total, t_sift_desc, t_colmap;
    std::vector<double> ceiling, ceiling_blas, ceiling_bf16;
    std::string colmap_note;
    // The frame stage's network methods, where their weights are present, in
    // the precision of the extraction total: the default first (the project's
    // own weights, always shipped), then the published networks.
    struct FrameVariant {
      FrameMethod method;
      std::unique_ptr<FrameEstimator> estimator;
      std::vector<double> seconds, inference;
    };
    std::vector<FrameVariant> frame_variants;
    std::string frames_skipped;
    const FrameMethod default_frames = DefaultFrameMethod(DescriptorKind::kGeoDesc);
    for (FrameMethod m : {default_frames, FrameMethod::kOriNet, FrameMethod::kAffNet, FrameMethod::kAffNetOriNet}) {
      FrameOptions fo;
      fo.method = m;
      try {
        frame_variants.push_back({m, std::make_unique<FrameEstimator>(fo, base), {}});
      } catch (const Error& e) {
        frames_skipped = e.what();
        break;
      }
    }
    size_t n = 0;
    for (int r = 0; r < std::max(1, args->repeat); ++r) {
      Timer timer;
      Keypoints kps = DetectSiftKeypoints(gray, detector);
      t_detect.push_back(timer.Seconds());
      n = kps.size();
      double pyramid = 0, crop = 0;
      std::vector<float> patches = CropStandardizedPatches(gray, kps, model.window_k, &pyramid, &crop);
      t_pyramid.push_back(pyramid);
      t_crop.push_back(crop);
      double crop_scalar = 0;
      CropStandardizedPatches(gray, kps, model.window_k, nullptr, &crop_scalar, false);  // the scalar loop
      t_crop_scalar.push_back(crop_scalar);
      for (FrameVariant& f : frame_variants) {
        // Warm-up on the same keypoints: oneDNN makes its primitives per batch shape on first use.
        Keypoints copy = kps, warm = kps;
        f.estimator->Estimate(gray, &warm);
        FrameTimings ft;
        timer.Restart();
        f.estimator->Estimate(gray, &copy, &ft);
        f.seconds.push_back(timer.Seconds());
        f.inference.push_back(ft.inference);
      }
      for (Variant& v : variants) {
        v.desc.create(static_cast<int>(n), 128, CV_32F);
        v.net->Describe(patches.data(), std::min<size_t>(n, 64), v.desc.ptr<float>());  // warm-up
        timer.Restart();
        v.net->Describe(patches.data(), n, v.desc.ptr<float>());
        v.seconds.push_back(timer.Seconds());
      }
      GemmCeiling c = MeasureGemmCeiling(9, args->threads, bf16_skipped.empty());
      ceiling.push_back(c.onednn_gflops);
      ceiling_blas.push_back(c.blas_gflops);
      ceiling_bf16.push_back(c.onednn_bf16_gflops);
      // Matching n x n: the image against a noisy copy of itself.
      cv::Mat desc = variants[chosen].desc;
      cv::Mat other = SyntheticDescriptorPair(static_cast<int>(n), 7).second * 0.2 + desc;
      for (int i = 0; i < other.rows; ++i) other.row(i) /= cv::norm(other.row(i));
      timer.Restart();
      std::vector<Match> m = MatchDescriptors(desc, other, MatchOptions{});
      t_match.push_back(timer.Seconds());
      // Baselines: OpenCV SIFT detect + describe, describe alone on our keypoints, COLMAP.
      timer.Restart();
      std::vector<cv::KeyPoint> cv_kps;
      cv::Mat cv_desc;
      cv::SIFT::create(args->keypoints)->detectAndCompute(gray, cv::noArray(), cv_kps, cv_desc);
      t_sift_total.push_back(timer.Seconds());
      timer.Restart();
      ComputeSiftDescriptors(gray, kps, false);
      t_sift_desc.push_back(timer.Seconds());
      if (args->colmap) {
        int threads = args->threads > 0 ? args->threads : static_cast<int>(std::thread::hardware_concurrency());
        double s = ColmapExtractionSeconds(args->image, args->keypoints, threads, &colmap_note);
        if (s > 0) t_colmap.push_back(s);
      }
    }
    const double detect = Median(t_detect), pyramid = Median(t_pyramid), crop = Median(t_crop);
    const double match = Median(t_match), ceil = Median(ceiling);
    const double madds = L2NetMultiplyAddsPerPatch();
    const double gflop = 2.0 * madds * n / 1e9;
    std::printf("image %dx%d, %zu keypoints, model window k = %.2f, %d repeats (medians), device %s, %d threads\n",
                gray.cols, gray.rows, n, model.window_k, args->repeat, reference.device_name().c_str(),
                args->threads > 0 ? args->threads : static_cast<int>(std::thread::hardware_concurrency()));
    std::printf("CPU: %s\n", HostCpu().Label().c_str());
    std::printf("ceiling: oneDNN fp32 GEMM (1x1 conv on oneDNN tensors, 16384x256 by 256x256) %.0f GFLOP/s = %.0f patches/s of %.1f MFLOP; "
                "BLAS sgemm %.0f GFLOP/s; ",
                ceil, ceil * 1e9 / (2 * madds), 2 * madds / 1e6, Median(ceiling_blas));
    if (bf16_skipped.empty()) std::printf("oneDNN bf16 GEMM %.0f GFLOP/s\n", Median(ceiling_bf16));
    else std::printf("oneDNN bf16 GEMM skipped\n");
    if (!bf16_skipped.empty()) std::printf("bf16 skipped: %s\n", bf16_skipped.c_str());
    std::printf("int8: quantised engines in this LibTorch: %s\n", QuantizedEngines().c_str());
    std::printf("  detection (SIFT DoG)     %8.1f ms\n", detect * 1e3);
    std::printf("  scale-space pyramid      %8.1f ms\n", pyramid * 1e3);
    std::printf("  cropping + standardise   %8.1f ms   (%zu patches; scalar loop %.1f ms -> x%.2f)\n", crop * 1e3, n,
                Median(t_crop_scalar) * 1e3, Median(t_crop_scalar) / crop);
    const double ref_time = Median(variants[0].seconds);
    for (Variant& v : variants) {
      double t = Median(v.seconds), mean_cos = 1;
      double min_cos = MinCosine(v.desc, variants[0].desc, &mean_cos);
      double max_diff = cv::norm(v.desc, variants[0].desc, cv::NORM_INF);
      std::printf("  inference %-28s %8.1f ms  %6.0f patches/s  %5.0f GFLOP/s  %4.0f%% of fp32 ceiling  "
                  "x%.2f vs reference  | vs reference: max|diff| %.1e, cosine min %.5f mean %.6f\n",
                  v.name.c_str(), t * 1e3, n / t, gflop / t, 100 * gflop / t / ceil, ref_time / t, max_diff, min_cos,
                  mean_cos);
    }
    const double infer = Median(variants[chosen].seconds);
    const double total = detect + pyramid + crop + infer;
    std::printf("  matching %zux%zu mutual+ratio %6.1f ms\n", n, n, match * 1e3);
    std::printf("  GeoDesc extraction total (%s) %8.1f ms  (network %.0f%%; SIFT's frames, no frame stage)\n",
                variants[chosen].name.c_str(), total * 1e3, 100 * infer / total);
    for (const FrameVariant& f : frame_variants) {
      const double t = Median(f.seconds);
      std::printf("  frame stage --frames %-14s %8.1f ms  (networks %.1f ms, %s) -> +%.0f%% of the extraction "
                  "total%s\n",
                  FrameMethodName(f.method), t * 1e3, Median(f.inference) * 1e3, f.estimator->backend_name().c_str(),
                  100 * t / total, f.method == default_frames ? " (the default)" : "");
    }
    if (!frames_skipped.empty()) std::printf("  frame stage not measured: %s\n", frames_skipped.c_str());
    const double sift_total = Median(t_sift_total), sift_desc = Median(t_sift_desc);
    std::printf("baseline OpenCV SIFT detectAndCompute %8.1f ms -> GeoDesc / SIFT = %.2fx\n", sift_total * 1e3,
                total / sift_total);
    std::printf("baseline OpenCV SIFT descriptors on the same keypoints %6.1f ms -> inference / SIFT-describe = %.2fx\n",
                sift_desc * 1e3, infer / sift_desc);
    if (!t_colmap.empty()) {
      const double colmap = Median(t_colmap);
      std::printf("baseline colmap feature_extractor (CPU, whole process) %8.1f ms -> GeoDesc / COLMAP = %.2fx\n",
                  colmap * 1e3, total / colmap);
    } else if (args->colmap) {
      std::printf("baseline colmap feature_extractor: not measured (%s)\n", colmap_note.c_str());
    }
  });
}

void RegisterMatchBench(CLI::App* bench) {
  struct Args {
    int count = 10000, repeat = 5;
    RatioFlags ratio;
    bool opencv = true;
    std::string device = "auto";
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = bench->add_subcommand("match", "N x N mutual + ratio matching against OpenCV BFMatcher and "
                                                 "against the GEMM alone");
  cmd->add_option("--count", args->count, "descriptors per side")->capture_default_str();
  cmd->add_option("--repeat", args->repeat, "repeats (median reported)")->capture_default_str();
  args->ratio.Add(cmd, "ratio test threshold (default: 0.89)", false);
  cmd->add_flag("!--no-opencv", args->opencv, "skip the OpenCV baseline");
  cmd->add_option("--device", args->device,
                  "where the LibTorch tensor search runs (auto: a CUDA GPU if there is one)")
      ->check(CLI::IsMember({"auto", "cpu", "cuda"}))->capture_default_str();
  cmd->callback([args] {
    Check(args->count >= 2, "--count must be >= 2");
    const Device device = ParseDevice(args->device);
    auto [a, b] = SyntheticDescriptorPair(args->count, 1);
    MatchOptions o;
    o.ratio = args->ratio.Resolve(0.89f);
    std::vector<double> t_ours, t_gemm, t_cv, t_dev, t_scalar;
    // Every block-product variant this CPU runs, timed in the same rounds.
    const CpuFeatures& cpu = HostCpu();
    std::vector<std::pair<const char*, BlockProductFn>> gemms = {{"SSE (x86-64-v2 baseline)", BlockProductSse}};
    if (cpu.avx2 && cpu.fma) gemms.push_back({"AVX2 + FMA", BlockProductAvx2});
    if (cpu.avx512f && cpu.avx512bw && cpu.avx512dq && cpu.avx512vl && cpu.fma)
      gemms.push_back({"AVX-512", BlockProductAvx512});
    std::vector<std::vector<double>> t_variant(gemms.size());
    std::vector<Match> ours, theirs, on_device, scalar;
    MatchOptions od = o;
    od.neighbour_search = [device](const cv::Mat& x, const cv::Mat& y) {
      return TwoNearestNeighboursOnDevice(x, y, device);
    };
    on_device = MatchDescriptors(a, b, od);  // warm-up: CUDA context, allocator
    double checksum = 0;
    for (int r = 0; r < std::max(1, args->repeat); ++r) {
      Timer timer;
      ours = MatchDescriptors(a, b, o);
      t_ours.push_back(timer.Seconds());
      timer.Restart();
      checksum += BlockedProductChecksum(a, b, o.block_size);
      t_gemm.push_back(timer.Seconds());
      timer.Restart();
      scalar = MatchFromTable(TwoNearestNeighbours(a, b, o.block_size, false), o);  // the portable scan
      t_scalar.push_back(timer.Seconds());
      for (size_t v = 0; v < gemms.size(); ++v) {
        timer.Restart();
        checksum += BlockedProductChecksum(a, b, o.block_size, gemms[v].second);
        t_variant[v].push_back(timer.Seconds());
      }
      timer.Restart();
      on_device = MatchDescriptors(a, b, od);
      t_dev.push_back(timer.Seconds());
      if (args->opencv && (r < 3)) {  // the baseline is slow: three runs are enough for its median
        timer.Restart();
        theirs = OpenCvMutualRatio(a, b, o.ratio);
        t_cv.push_back(timer.Seconds());
      }
    }
    const double flop = 2.0 * args->count * args->count * 128;
    const double ours_t = Median(t_ours), gemm_t = Median(t_gemm);
    std::printf("%d x %d descriptors (128-d, synthetic: unit Gaussian + noisy copy), mutual + ratio %.2f, "
                "%d repeats (medians), checksum %.3g\n", args->count, args->count, o.ratio, args->repeat, checksum);
    std::printf("CPU: %s; top-2 scan: %s\n", HostCpu().Label().c_str(),
                HasAvx512Kernels(HostCpu()) ? "AVX-512" : "scalar (no AVX-512F)");
    std::printf("  ours (blocked GEMM + fused top-2)   %8.1f ms  -> %zu matches\n", ours_t * 1e3, ours.size());
    std::printf("  the same with the scalar top-2 scan %8.1f ms  -> scalar / ours = %.2fx, %s matches\n",
                Median(t_scalar) * 1e3, Median(t_scalar) / ours_t,
                scalar.size() == ours.size() && std::equal(scalar.begin(), scalar.end(), ours.begin(),
                    [](const Match& x, const Match& y) { return x.a == y.a && x.b == y.b && x.distance == y.distance; })
                    ? "identical" : "DIFFERENT");
    std::printf("  the GEMM alone (same blocks)        %8.1f ms  = %.0f GFLOP/s -> ours / GEMM = %.2fx\n",
                gemm_t * 1e3, flop / gemm_t / 1e9, ours_t / gemm_t);
    for (size_t v = 0; v < gemms.size(); ++v) {
      const double t = Median(t_variant[v]);
      std::printf("    GEMM variant %-24s %8.1f ms  = %.0f GFLOP/s -> x%.2f vs SSE\n", gemms[v].first, t * 1e3,
                  flop / t / 1e9, Median(t_variant[0]) / t);
    }
    // How many of our matches another matcher also made.
    auto same_as_ours = [&](const std::vector<Match>& other) {
      size_t same = 0;
      std::vector<int64_t> want(static_cast<size_t>(args->count), -1);
      for (const Match& m : other) want[m.a] = m.b;
      for (const Match& m : ours) same += want[m.a] == static_cast<int64_t>(m.b);
      return same;
    };
    {
      const size_t same = same_as_ours(on_device);
      const double dev_t = Median(t_dev);
      std::printf("  LibTorch tensor search on %-4s     %8.1f ms  -> %zu matches (%zu identical to ours) -> "
                  "tensor / ours = %.2fx\n", MatchingDeviceName(device).c_str(), dev_t * 1e3, on_device.size(), same,
                  dev_t / ours_t);
    }
    if (!t_cv.empty()) {
      const size_t same = same_as_ours(theirs);
      const double cv_t = Median(t_cv);
      std::printf("  OpenCV BFMatcher knnMatch k=2 x2    %8.1f ms  -> %zu matches (%zu identical to ours) -> "
                  "OpenCV / ours = %.1fx\n", cv_t * 1e3, theirs.size(), same, cv_t / ours_t);
    }
  });
}

void RegisterExtractBench(CLI::App* bench) {
  struct Args {
    ExtractionFlags flags;
    std::string images_dir;
    int limit = 0, repeat = 1;
  };
  auto args = std::make_shared<Args>();
  args->flags.max_keypoints = 10000;
  CLI::App* cmd = bench->add_subcommand("extract", "Images/s of the pipelined extraction of a folder against its "
                                                   "stages run one after another");
  args->flags.Add(cmd);
  cmd->add_option("--images", args->images_dir, "a directory of images")->required();
  cmd->add_option("--limit", args->limit, "first N images only (0: all)")->capture_default_str();
  cmd->add_option("--repeat", args->repeat, "repeats of each mode, interleaved (median)")->capture_default_str();
  cmd->callback([args] {
    std::vector<std::string> images = ListImages(args->images_dir);
    if (args->limit > 0 && images.size() > static_cast<size_t>(args->limit)) images.resize(args->limit);
    Check(!images.empty(), args->images_dir + ": no images");
    fs::path out = fs::temp_directory_path() / ("geodesc-bench-extract-" + std::to_string(::getpid()));
    fs::create_directories(out);
    FeatureExtractor extractor(args->flags.ToOptions());
    const size_t n = images.size();
    auto file = [&](size_t i) { return (out / (fs::path(images[i]).filename().string() + ".gdf")).string(); };
    std::vector<double> t_seq, t_pipe, t_infer, t_rest;
    std::vector<cv::Mat> seq_desc(n);
    bool identical = true;
    for (int r = 0; r < std::max(1, args->repeat); ++r) {
      // One after another: load, detect, crop, infer, write.
      Timer wall;
      double infer = 0;
      for (size_t i = 0; i < n; ++i) {
        FeatureSet f = extractor.Extract(LoadGrayImage(images[i]));
        infer += extractor.timings().inference;
        WriteFeatureFile(file(i), f);
        seq_desc[i] = f.descriptors;
      }
      t_seq.push_back(wall.Seconds());
      t_infer.push_back(infer);
      t_rest.push_back(t_seq.back() - infer);
      PipelineTimings p = ExtractPipelined(
          extractor, n, [&](size_t i) { return LoadGrayImage(images[i]); },
          [&](size_t i, FeatureSet&& f) {
            identical = identical && f.descriptors.size == seq_desc[i].size &&
                        cv::norm(f.descriptors, seq_desc[i], cv::NORM_INF) == 0;
            WriteFeatureFile(file(i), f);
          });
      t_pipe.push_back(p.wall);
    }
    fs::remove_all(out);
    const double seq = Median(t_seq), pipe = Median(t_pipe), infer = Median(t_infer), rest = Median(t_rest);
    const NetworkOptions& net = extractor.network() ? extractor.network()->options() : NetworkOptions{};
    std::printf("%zu images from %s, %d keypoints max, %s %s, %d repeats (medians)\n", n, args->images_dir.c_str(),
                args->flags.max_keypoints, args->flags.descriptor.c_str(),
                extractor.network() ? extractor.network()->backend_name().c_str() : "", args->repeat);
    (void)net;
    std::printf("  sequential (sum of the stages)  %8.2f s  %.3f images/s  (inference %.2f s, the rest %.2f s)\n", seq,
                n / seq, infer, rest);
    std::printf("  pipelined                       %8.2f s  %.3f images/s  -> x%.2f vs sequential\n", pipe, n / pipe,
                seq / pipe);
    std::printf("  inference-only bound            %8.2f s  %.3f images/s  -> pipelined / bound = %.2f\n", infer,
                n / infer, infer / pipe);
    std::printf("  pipelined descriptors identical to sequential: %s\n", identical ? "yes" : "NO");
    if (args->flags.domain_pooling > 1) {
      // The cost of pooling: the same images one after another without it,
      // interleaved with the pooled extractor in this process.
      ExtractionFlags plain_flags = args->flags;
      plain_flags.domain_pooling = 1;
      FeatureExtractor plain(plain_flags.ToOptions());
      std::vector<double> t_plain, t_pooled;
      for (int r = 0; r < std::max(1, args->repeat); ++r) {
        for (FeatureExtractor* e : {&plain, &extractor}) {
          Timer wall;
          for (size_t i = 0; i < n; ++i) e->Extract(LoadGrayImage(images[i]));
          (e == &plain ? t_plain : t_pooled).push_back(wall.Seconds());
        }
      }
      std::printf("  sequential, %d windows pooled   %8.2f s against %.2f s with one -> x%.2f the time\n",
                  args->flags.domain_pooling, Median(t_pooled), Median(t_plain), Median(t_pooled) / Median(t_plain));
    }
  });
}

void RegisterTrainBench(CLI::App* bench) {
  struct Args {
    std::string config, model;
    std::vector<std::string> data;
    int repeats = 5, threads = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = bench->add_subcommand("train", "Training steps in fp32 against bf16 autocast (same batch, same "
                                                 "starting weights, interleaved), and how far bf16 is from fp32");
  cmd->add_option("--config", args->config, "training configuration (batch shape, loss); default: paper settings");
  cmd->add_option("--model", args->model, "start from these weights (default: random)");
  cmd->add_option("--data", args->data, "prepared scenes to draw the batch from (default: synthetic patches)");
  cmd->add_option("--repeats", args->repeats, "timed steps per precision (median reported)")->capture_default_str();
  cmd->add_option("--threads", args->threads, "CPU threads (0: all cores)")->capture_default_str();
  cmd->callback([args] {
    StepBenchmarkOptions options;
    if (!args->config.empty()) options.config = ReadTrainConfig(args->config);
    if (args->threads > 0) options.config.threads = args->threads;
    options.config.precision = Precision::kFp32;
    options.repeats = args->repeats;
    options.model_path = args->model;
    options.data_dirs = args->data;
    StepBenchmarkResult r = BenchmarkTrainSteps(options);
    std::printf("training step, %d patches (%s), %s weights, %d repeats (median)\n", r.patches_per_step,
                r.batch_source.c_str(), args->model.empty() ? "random" : args->model.c_str(), args->repeats);
    std::printf("  CPU: %s; AVX512-BF16: %s\n", HostCpu().Label().c_str(),
                r.native_bf16 ? "yes" : "no (bf16 is emulated where it runs)");
    std::printf("  fp32            %8.3f s/step  %7.0f patches/s\n", r.fp32_seconds, r.patches_per_step / r.fp32_seconds);
    if (!r.bf16_skipped.empty()) {
      std::printf("  bf16 autocast   skipped: %s\n", r.bf16_skipped.c_str());
      return;
    }
    std::printf("  bf16 autocast   %8.3f s/step  %7.0f patches/s  -> x%.2f vs fp32\n", r.bf16_seconds,
                r.patches_per_step / r.bf16_seconds, r.fp32_seconds / r.bf16_seconds);
    std::printf("  bf16 vs fp32, same weights and batch: loss %.6g vs %.6g (%+.3f%%), gradient cosine %.5f, "
                "norm ratio %.4f, descriptor cosine min %.5f mean %.6f\n",
                r.bf16_loss, r.fp32_loss, 100 * (r.bf16_loss - r.fp32_loss) / r.fp32_loss, r.gradient_cosine,
                r.gradient_norm_ratio, r.descriptor_cosine_min, r.descriptor_cosine_mean);
  });
}

}  // namespace

void RegisterBench(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Speed benchmarks (print ratios against baselines)");
  bench->require_subcommand(1);
  RegisterSpeed(bench);
  RegisterMatchBench(bench);
  RegisterExtractBench(bench);
  RegisterTrainBench(bench);
}

}  // namespace geodesc::cli
