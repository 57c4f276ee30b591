#include "training/frame_network_trainer.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "dataset/scene_dataset.h"
#include "training/checkpoint_file.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc {

namespace fs = std::filesystem;

namespace {

constexpr int kOriIn[6] = {1, 16, 16, 32, 32, 64};
constexpr int kOriOut[6] = {16, 16, 32, 32, 64, 64};
constexpr int kOriStride[6] = {1, 1, 2, 1, 2, 1};

// The frame stage's R(angle) = [[cos, sin], [-sin, cos]].
Eigen::Matrix2d OriRotation(double angle) {
  Eigen::Matrix2d r;
  r << std::cos(angle), std::sin(angle), -std::sin(angle), std::cos(angle);
  return r;
}

}  // namespace

TrainableFrameNetImpl::TrainableFrameNetImpl(FrameNetworkKind k) : kind(k) {
  torch::nn::Sequential seq;
  for (int i = 0; i < 6; ++i) {
    seq->push_back(torch::nn::Conv2d(
        torch::nn::Conv2dOptions(kOriIn[i], kOriOut[i], 3).stride(kOriStride[i]).padding(1).bias(false)));
    seq->push_back(torch::nn::BatchNorm2d(torch::nn::BatchNorm2dOptions(kOriOut[i]).affine(false)));
    seq->push_back(torch::nn::ReLU());
  }
  seq->push_back(torch::nn::Dropout(0.25));
  const bool ori = kind == FrameNetworkKind::kOriNet;  // OriNet: 2 outputs, padding 1; AffNet: 3, padding 0
  seq->push_back(torch::nn::Conv2d(torch::nn::Conv2dOptions(64, ori ? 2 : 3, 8).padding(ori ? 1 : 0).bias(true)));
  features = register_module("features", seq);
}

torch::Tensor TrainableFrameNetImpl::forward(torch::Tensor x) {
  // The authors' input_norm, as FrameNetwork::Run applies it (unbiased std).
  const int64_t n = x.size(0);
  torch::Tensor flat = x.reshape({n, -1});
  torch::Tensor mean = flat.mean(1).view({n, 1, 1, 1});
  torch::Tensor std = flat.std(1, /*unbiased=*/true).view({n, 1, 1, 1}) + 1e-7;
  return torch::tanh(features->forward((x - mean) / std)).mean({2, 3});
}

StateDict FrameNetStateDict(TrainableFrameNet& net) {
  StateDict d;
  auto put = [&](const std::string& key, const torch::Tensor& t) {
    torch::Tensor c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
    StateDictTensor s;
    s.shape = c.sizes().vec();
    s.values.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    d[key] = std::move(s);
  };
  for (const auto& p : net->named_parameters()) put(p.key(), p.value());
  for (const auto& b : net->named_buffers())
    if (b.key().find("num_batches_tracked") == std::string::npos) put(b.key(), b.value());
  return d;
}

void LoadFrameNet(const StateDict& weights, TrainableFrameNet& net, const std::string& name) {
  torch::NoGradGuard no_grad;
  auto load = [&](const std::string& key, torch::Tensor& t) {
    auto it = weights.find(key);
    const std::string arch = FrameNetworkName(net->kind);
    Check(it != weights.end(), name + ": no '" + key + "' (not an " + arch + " state dict)");
    Check(it->second.shape == t.sizes().vec(), name + ": '" + key + "' has the wrong shape for " + arch);
    t.copy_(torch::from_blob(const_cast<float*>(it->second.values.data()), it->second.shape, torch::kFloat32));
  };
  for (auto& p : net->named_parameters()) load(p.key(), p.value());
  for (auto& b : net->named_buffers())
    if (b.key().find("num_batches_tracked") == std::string::npos) load(b.key(), b.value());
}

void WriteFrameNet(const std::string& path, TrainableFrameNet& net) {
  const std::vector<uint8_t> bytes = LegacyTorchStateDictBytes(FrameNetStateDict(net));
  WriteFileAtomic(path, bytes.data(), bytes.size());
}

double RelativeRotationAngle(const Eigen::Matrix2d& t) {
  // For det > 0, Q of T = Q P turns by atan2(c - b, a + d).
  return std::atan2(t(1, 0) - t(0, 1), t(0, 0) + t(1, 1));
}

double Anisotropy(const Eigen::Matrix2d& t) {
  const Eigen::Vector2d s = Eigen::JacobiSVD<Eigen::Matrix2d>(t).singularValues();
  return s(1) > 0 ? s(0) / s(1) : INFINITY;
}

void FrameInputFromCrop(const uint8_t* crop, int crop_size, double crop_span, double window_k, double region,
                        double angle, float* out) {
  // Network pixel (u, v) is at (2 region / 32) F R (u - 16, v - 16) sigma, crop
  // pixel c at (crop_span window_k / S) F (c - S / 2).
  const double k = (2 * region / 32) / (crop_span * window_k / crop_size);
  const Eigen::Matrix2d m = k * OriRotation(angle);
  const double centre = crop_size / 2.0;
  const int last = crop_size - 1;
  for (int v = 0; v < 32; ++v) {
    for (int u = 0; u < 32; ++u) {
      const double x = centre + m(0, 0) * (u - 16) + m(0, 1) * (v - 16);
      const double y = centre + m(1, 0) * (u - 16) + m(1, 1) * (v - 16);
      const double fx = std::clamp(x, 0.0, static_cast<double>(last));
      const double fy = std::clamp(y, 0.0, static_cast<double>(last));
      const int x0 = std::min(static_cast<int>(fx), last - 1), y0 = std::min(static_cast<int>(fy), last - 1);
      const double ax = fx - x0, ay = fy - y0;
      const uint8_t* p = crop + static_cast<size_t>(y0) * crop_size + x0;
      out[v * 32 + u] = static_cast<float>((1 - ay) * ((1 - ax) * p[0] + ax * p[1]) +
                                           ay * ((1 - ax) * p[crop_size] + ax * p[crop_size + 1]));
    }
  }
}

namespace {

// cos and sin of theta_b - theta_a + phi per pair, from the unnormalised outputs.
std::pair<torch::Tensor, torch::Tensor> OriAngleDifference(const torch::Tensor& ya, const torch::Tensor& yb,
                                                        const torch::Tensor& phi) {
  auto unit = [](const torch::Tensor& y) {
    torch::Tensor r = (y.pow(2).sum(1) + 1e-12).sqrt();
    return std::make_pair(y.select(1, 0) / r, y.select(1, 1) / r);  // sin, cos of atan2(y0, y1)
  };
  auto [sa, ca] = unit(ya);
  auto [sb, cb] = unit(yb);
  const torch::Tensor cp = torch::cos(phi), sp = torch::sin(phi);
  // theta_a - phi
  const torch::Tensor c = ca * cp + sa * sp, s = sa * cp - ca * sp;
  return {cb * c + sb * s, sb * c - cb * s};
}

}  // namespace

torch::Tensor OrientationLoss(const torch::Tensor& ya, const torch::Tensor& yb, const torch::Tensor& phi,
                              const torch::Tensor& w) {
  const torch::Tensor cos_d = OriAngleDifference(ya, yb, phi).first;
  return ((1 - cos_d) * w).sum() / w.sum().clamp_min(1e-12);
}

std::vector<double> OrientationErrorsDegrees(const torch::Tensor& ya, const torch::Tensor& yb,
                                             const torch::Tensor& phi) {
  auto [c, s] = OriAngleDifference(ya.detach(), yb.detach(), phi);
  torch::Tensor d = torch::atan2(s, c).abs().to(torch::kFloat64).contiguous() * (180.0 / M_PI);
  return std::vector<double>(d.data_ptr<double>(), d.data_ptr<double>() + d.numel());
}

torch::Tensor AffNetShapeTensor(const torch::Tensor& x) {
  // AffNetShape: a00 = 1 + x0, a10 = x1, a11 = 1 + x2, a01 = 0.
  const torch::Tensor a00 = 1 + x.select(1, 0), a10 = x.select(1, 1), a11 = 1 + x.select(1, 2);
  const torch::Tensor det = (a00 * a11).abs().sqrt() + 1e-10;
  const torch::Tensor b = a00.abs() + 1e-10;
  const torch::Tensor zero = torch::zeros_like(det);
  return torch::stack({b / det, zero, a10 * a00 / (b * det), det / b}, 1);
}

torch::Tensor ShapeResidual(const torch::Tensor& xa, const torch::Tensor& xb, const torch::Tensor& t) {
  const torch::Tensor a = AffNetShapeTensor(xa), b = AffNetShapeTensor(xb);
  auto e = [](const torch::Tensor& m, int i) { return m.select(1, i); };
  // T A_a
  const torch::Tensor m00 = e(t, 0) * e(a, 0) + e(t, 1) * e(a, 2), m01 = e(t, 1) * e(a, 3);
  const torch::Tensor m10 = e(t, 2) * e(a, 0) + e(t, 3) * e(a, 2), m11 = e(t, 3) * e(a, 3);
  // A_b^-1 = [[1 / b00, 0], [-b10 / (b00 b11), 1 / b11]] (lower triangular).
  const torch::Tensor i00 = 1 / e(b, 0), i10 = -e(b, 2) / (e(b, 0) * e(b, 3)), i11 = 1 / e(b, 3);
  return torch::stack({i00 * m00, i00 * m01, i10 * m00 + i11 * m10, i10 * m01 + i11 * m11}, 1);
}

namespace {

// |M|_F^2 / det M per pair (r + 1/r for axis ratio r; det M > 0 as det T > 0).
torch::Tensor ShapeSpread(const torch::Tensor& xa, const torch::Tensor& xb, const torch::Tensor& t) {
  const torch::Tensor m = ShapeResidual(xa, xb, t);
  const torch::Tensor det = m.select(1, 0) * m.select(1, 3) - m.select(1, 1) * m.select(1, 2);
  return m.pow(2).sum(1) / det.clamp_min(1e-12);
}

}  // namespace

torch::Tensor ShapeLoss(const torch::Tensor& xa, const torch::Tensor& xb, const torch::Tensor& t,
                        const torch::Tensor& w) {
  // (log r)^2 = acosh(s / 2)^2, smooth at s = 2 (its slope tends to 1); kept off 2 where acosh' is 0 / 0.
  const torch::Tensor s = ShapeSpread(xa, xb, t).clamp_min(2 + 1e-6);
  return (torch::acosh(s / 2).pow(2) * w).sum() / w.sum().clamp_min(1e-12);
}

std::vector<double> ShapeAxisRatios(const torch::Tensor& xa, const torch::Tensor& xb, const torch::Tensor& t) {
  torch::Tensor s = ShapeSpread(xa.detach(), xb.detach(), t).to(torch::kFloat64).clamp_min(2);
  torch::Tensor r = ((s + (s * s - 4).sqrt()) / 2).contiguous();
  return std::vector<double>(r.data_ptr<double>(), r.data_ptr<double>() + r.numel());
}

const char* FrameWeightsFileName(FrameNetworkKind kind) {
  return kind == FrameNetworkKind::kOriNet ? "orinet.pth" : "affnet.pth";
}

double FrameTrainOptions::MaxAnisotropy() const {
  if (max_anisotropy > 0) return max_anisotropy;
  return kind == FrameNetworkKind::kOriNet ? 2.0 : 4.0;
}

void FrameTrainOptions::Check() const {
  geodesc::Check(!scenes.empty(), "train-frames: no --scenes given");
  geodesc::Check(!validation.empty(), "train-frames: no --validation scenes given (held out, for the angle error)");
  for (const std::string& v : validation)
    for (const std::string& s : scenes)
      geodesc::Check(fs::path(v).lexically_normal() != fs::path(s).lexically_normal(),
                     "train-frames: " + v + " is both a training and a validation scene");
  geodesc::Check(!out_dir.empty(), "train-frames: no --out directory given");
  geodesc::Check(steps > 0, "train-frames: --steps must be positive");
  geodesc::Check(batch_pairs >= 2, "train-frames: --batch must be at least 2 pairs (BatchNorm needs a batch)");
  geodesc::Check(std::isfinite(lr) && lr > 0, "train-frames: --lr must be positive");
  geodesc::Check(std::isfinite(weight_decay) && weight_decay >= 0, "train-frames: --weight-decay must be >= 0");
  geodesc::Check(validate_every > 0 && checkpoint_every > 0, "train-frames: validation and checkpoint intervals must be positive");
  geodesc::Check(validation_pairs > 0, "train-frames: --validation-pairs must be positive");
  geodesc::Check(std::isfinite(region) && region > 0 && region <= 64, "train-frames: --region must be in (0, 64] sigmas");
  geodesc::Check(max_surface_variation >= 0, "train-frames: --max-surface-variation must be >= 0");
  geodesc::Check(max_anisotropy == 0 || max_anisotropy >= 1, "train-frames: --max-anisotropy must be 0 or >= 1");
  geodesc::Check(threads >= 0, "train-frames: --threads must be >= 0");
}

nlohmann::json FrameTrainOptions::ToJson() const {
  return {{"network", FrameNetworkName(kind)}, {"scenes", scenes}, {"validation", validation}, {"batch_pairs", batch_pairs}, {"lr", lr},
          {"weight_decay", weight_decay}, {"seed", seed}, {"validation_pairs", validation_pairs}, {"region", region},
          {"max_surface_variation", max_surface_variation}, {"max_anisotropy", MaxAnisotropy()}, {"init", init}};
}

namespace {

struct OriScene {
  SceneDataset data;
  std::shared_ptr<PatchArray> crops;
};

struct OriPair {
  uint32_t scene, a, b;
  Eigen::Matrix2d t;  // RelativePatchAffine
};

std::vector<OriPair> UsableOriPairs(const std::vector<OriScene>& scenes, const FrameTrainOptions& o) {
  std::vector<OriPair> pairs;
  for (uint32_t s = 0; s < scenes.size(); ++s) {
    const SceneDataset& d = scenes[s].data;
    for (const ImagePairSet& set : d.pairs) {
      for (const Correspondence& c : set.correspondences) {
        if (std::max(d.geometry[c.patch_a].surface_variation, d.geometry[c.patch_b].surface_variation) >
            o.max_surface_variation)
          continue;
        const float* ja = d.geometry[c.patch_a].plane;
        const float* jb = d.geometry[c.patch_b].plane;
        if (ja[0] * ja[3] - ja[1] * ja[2] == 0 || jb[0] * jb[3] - jb[1] * jb[2] == 0) continue;  // unknown plane
        const Eigen::Matrix2d t = RelativePatchAffine(d, c.patch_a, c.patch_b);
        // A mirrored T (a plane seen from behind) has no rotation to learn.
        if (!t.allFinite() || t.determinant() <= 0 || Anisotropy(t) > o.MaxAnisotropy()) continue;
        pairs.push_back({s, c.patch_a, c.patch_b, t});
      }
    }
  }
  return pairs;
}

std::vector<OriScene> OpenOriScenes(const std::vector<std::string>& dirs) {
  std::vector<OriScene> scenes;
  for (const std::string& dir : dirs) {
    OriScene s;
    s.data = ReadSceneDataset(dir);
    RequirePatchGeometry(s.data);
    s.crops = OpenWideCrops(s.data);
    scenes.push_back(std::move(s));
  }
  return scenes;
}

// The two networks' inputs (a's then b's, 2n x 1 x 32 x 32) and phi for pairs
// turned by angles (alpha_a, alpha_b).
struct OriBatch {
  torch::Tensor x, phi, t;  // t: the turned T, N x 4 row-major (for the shape loss)
};

OriBatch MakeOriBatch(const std::vector<OriScene>& scenes, const std::vector<OriPair>& pairs, const std::vector<size_t>& which,
                const std::vector<std::pair<double, double>>& angles, double region) {
  const int64_t n = static_cast<int64_t>(which.size());
  OriBatch b;
  b.x = torch::empty({2 * n, 1, 32, 32}, torch::kFloat32);
  b.phi = torch::empty({n}, torch::kFloat32);
  b.t = torch::empty({n, 4}, torch::kFloat32);
  float* x = b.x.data_ptr<float>();
  float* phi = b.phi.data_ptr<float>();
  float* t = b.t.data_ptr<float>();
  for (int64_t i = 0; i < n; ++i) {
    const OriPair& p = pairs[which[i]];
    const OriScene& s = scenes[p.scene];
    const auto [aa, ab] = angles[i];
    FrameInputFromCrop(s.crops->patch(p.a), s.data.crop_size, s.data.crop_span, s.data.window_k, region, aa,
                       x + i * 1024);
    FrameInputFromCrop(s.crops->patch(p.b), s.data.crop_size, s.data.crop_span, s.data.window_k, region, ab,
                       x + (n + i) * 1024);
    // The turned patches' relative transform: R(ab)^-1 T R(aa).
    const Eigen::Matrix2d turned = OriRotation(ab).transpose() * p.t * OriRotation(aa);
    phi[i] = static_cast<float>(RelativeRotationAngle(turned));
    for (int e = 0; e < 4; ++e) t[4 * i + e] = static_cast<float>(turned(e / 2, e % 2));
  }
  return b;
}

double OriMedian(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The held-out median: angle error (OriNet) or residual axis ratio (AffNet).
double ValidateOri(TrainableFrameNet& net, const std::vector<OriScene>& scenes, const std::vector<OriPair>& pairs,
                const std::vector<std::pair<double, double>>& angles, double region) {
  torch::NoGradGuard no_grad;
  net->eval();
  std::vector<double> errors;
  constexpr size_t kChunk = 256;
  for (size_t start = 0; start < pairs.size(); start += kChunk) {
    std::vector<size_t> which;
    for (size_t i = start; i < std::min(pairs.size(), start + kChunk); ++i) which.push_back(i);
    const std::vector<std::pair<double, double>> a(angles.begin() + start, angles.begin() + start + which.size());
    OriBatch b = MakeOriBatch(scenes, pairs, which, a, region);
    torch::Tensor y = net->forward(b.x);
    const int64_t n = static_cast<int64_t>(which.size());
    std::vector<double> e = net->kind == FrameNetworkKind::kOriNet
                                ? OrientationErrorsDegrees(y.slice(0, 0, n), y.slice(0, n, 2 * n), b.phi)
                                : ShapeAxisRatios(y.slice(0, 0, n), y.slice(0, n, 2 * n), b.t);
    errors.insert(errors.end(), e.begin(), e.end());
  }
  net->train();
  return OriMedian(errors);
}

// Keeps log.csv's rows up to `step` (a resumed run rewrites what followed).
void TrimOriLog(const std::string& path, int step) {
  std::istringstream in(ReadFileText(path));
  std::string line, kept;
  std::getline(in, line);
  kept = line + "\n";
  while (std::getline(in, line)) {
    try {
      if (std::stoi(line) <= step) kept += line + "\n";
    } catch (const std::exception&) {
    }
  }
  WriteFileAtomic(path, kept);
}

}  // namespace

FrameTrainResult TrainFrameNetwork(const FrameTrainOptions& o) {
  o.Check();
  auto log = [&](const std::string& m) { if (o.log) o.log(m); };
  if (o.threads > 0) torch::set_num_threads(o.threads);

  const std::vector<OriScene> train = OpenOriScenes(o.scenes), val = OpenOriScenes(o.validation);
  // Crops far softer than the frame stage's input (FrameNetworkSampler: 0.75 of its pixels) teach
  // the network on patches it will not see.
  for (const std::vector<OriScene>* scenes : {&train, &val})
    for (const OriScene& s : *scenes)
      if (s.data.crop_blur > 2 * 0.75 * 2 * o.region / 32)
        log("train-frames: " + s.data.index_path + ": crops cut at a blur of " + std::to_string(s.data.crop_blur) +
            " sigma, softer than the frame stage's input (prepare --force re-cuts them)");
  const std::vector<OriPair> train_pairs = UsableOriPairs(train, o);
  std::vector<OriPair> val_pairs = UsableOriPairs(val, o);
  Check(!train_pairs.empty(), "train-frames: no usable pairs in the training scenes (all beyond "
                              "--max-surface-variation or --max-anisotropy, or no known planes)");
  Check(!val_pairs.empty(), "train-frames: no usable pairs in the validation scenes");
  // The validation set, drawn once: a fixed subset, each pair turned by fixed angles.
  std::mt19937_64 val_rng(o.seed ^ 0x9e3779b97f4a7c15ull);
  std::shuffle(val_pairs.begin(), val_pairs.end(), val_rng);
  if (val_pairs.size() > static_cast<size_t>(o.validation_pairs)) val_pairs.resize(o.validation_pairs);
  std::uniform_real_distribution<double> turn(0, 2 * M_PI);
  std::vector<std::pair<double, double>> val_angles;
  for (size_t i = 0; i < val_pairs.size(); ++i) val_angles.emplace_back(turn(val_rng), turn(val_rng));

  fs::create_directories(o.out_dir);
  const fs::path out(o.out_dir);
  const std::string config_path = (out / "config.json").string(), checkpoint_path = (out / "checkpoint.pt").string();
  const std::string log_path = (out / "log.csv").string();
  std::error_code ec;
  const bool have_checkpoint = fs::exists(checkpoint_path, ec);
  Check(!have_checkpoint || o.resume, checkpoint_path + ": a run is there already (--resume continues it)");

  torch::manual_seed(o.seed);
  TrainableFrameNet net(o.kind);
  if (!o.init.empty()) {
    const std::vector<uint8_t> bytes = ReadFileBytes(o.init);
    LoadFrameNet(ParseLegacyTorchStateDict(bytes.data(), bytes.size(), o.init), net, o.init);
  }
  const bool ori = o.kind == FrameNetworkKind::kOriNet;
  const std::string weights_path = (out / FrameWeightsFileName(o.kind)).string();
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(o.lr).weight_decay(o.weight_decay));

  FrameTrainResult result;
  result.metric = ori ? "median angle error (degrees)" : "median residual axis ratio";
  if (!ori) {  // what circles (no shape) leave: T's own axis ratio
    std::vector<double> r;
    for (const OriPair& p : val_pairs) r.push_back(Anisotropy(p.t));
    result.untrained_reference = OriMedian(r);
  }
  result.train_pairs = train_pairs.size();
  result.validation_pairs = val_pairs.size();
  result.steps = o.steps;
  double best = INFINITY;
  if (have_checkpoint) {
    nlohmann::json stored = nlohmann::json::parse(ReadFileText(config_path), nullptr, false);
    Check(!stored.is_discarded() && stored == o.ToJson(),
          config_path + ": the run was started with a different configuration");
    try {
      torch::serialize::InputArchive archive, model_archive, optim_archive;
      archive.load_from(checkpoint_path);
      archive.read("model", model_archive);
      archive.read("optimizer", optim_archive);
      net->load(model_archive);
      optimizer.load(optim_archive);
      c10::IValue v;
      archive.read("step", v);
      result.start_step = static_cast<int>(v.toInt());
      archive.read("best", v);
      best = v.toDouble();
    } catch (const c10::Error& e) {
      throw Error(checkpoint_path + ": unreadable checkpoint (" + e.what_without_backtrace() + ")");
    }
    if (fs::exists(log_path, ec)) TrimOriLog(log_path, result.start_step);
    log("resuming " + o.out_dir + " at step " + std::to_string(result.start_step));
  } else {
    WriteFileAtomic(config_path, o.ToJson().dump(2) + "\n");
    WriteFileAtomic(log_path, ori ? "step,loss,val_median_deg\n" : "step,loss,val_median_axis_ratio\n");
  }
  net->train();
  result.initial_validation = ValidateOri(net, val, val_pairs, val_angles, o.region);
  result.validation = result.initial_validation;
  log("train-frames: " + std::string(FrameNetworkName(o.kind)) + ", " + std::to_string(train_pairs.size()) +
      " training pairs, " + std::to_string(val_pairs.size()) + " validation pairs; " + result.metric + " " +
      std::to_string(result.initial_validation) +
      (ori ? "" : " (circles: " + std::to_string(result.untrained_reference) + ")"));
  if (!have_checkpoint) {  // best.pth always holds the network of best_validation
    best = result.initial_validation;
    WriteFrameNet((out / "best.pth").string(), net);
  }

  std::ofstream csv(log_path, std::ios::app);
  double loss_sum = 0;
  int loss_count = 0;
  for (int step = result.start_step + 1; step <= o.steps; ++step) {
    // Seeded by step, so that a resumed run draws what the unbroken one would.
    std::mt19937_64 rng(o.seed * 1000003ull + static_cast<uint64_t>(step));
    torch::manual_seed(o.seed * 1000003ull + static_cast<uint64_t>(step));
    std::uniform_int_distribution<size_t> pick(0, train_pairs.size() - 1);
    std::vector<size_t> which(o.batch_pairs);
    std::vector<std::pair<double, double>> angles(o.batch_pairs);
    for (int i = 0; i < o.batch_pairs; ++i) {
      which[i] = pick(rng);
      // Turned at random: the detected frames already agree roughly (SIFT's
      // orientation), and the network must learn to turn any patch.
      angles[i] = {turn(rng), turn(rng)};
    }
    OriBatch b = MakeOriBatch(train, train_pairs, which, angles, o.region);
    const int64_t n = o.batch_pairs;
    torch::Tensor y = net->forward(b.x);
    torch::Tensor loss = ori ? OrientationLoss(y.slice(0, 0, n), y.slice(0, n, 2 * n), b.phi, torch::ones({n}))
                             : ShapeLoss(y.slice(0, 0, n), y.slice(0, n, 2 * n), b.t, torch::ones({n}));
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
    loss_sum += loss.item<double>();
    ++loss_count;

    const bool last = step == o.steps;
    std::string val_field;
    if (step % o.validate_every == 0 || last) {
      result.validation = ValidateOri(net, val, val_pairs, val_angles, o.region);
      val_field = std::to_string(result.validation);
      if (result.validation < best) {
        best = result.validation;
        WriteFrameNet((out / "best.pth").string(), net);
      }
    }
    if (!val_field.empty() || step % 100 == 0) {
      csv << step << ',' << loss_sum / loss_count << ',' << val_field << '\n' << std::flush;
      loss_sum = 0;
      loss_count = 0;
    }
    // Also at each validation, so that a resumed run knows what best.pth holds.
    if (step % o.checkpoint_every == 0 || last || !val_field.empty()) {
      WriteFrameNet(weights_path, net);
      WriteCheckpointFile(checkpoint_path, *net, optimizer,
                          {{"step", c10::IValue(static_cast<int64_t>(step))}, {"best", c10::IValue(best)}});
    }
    if (o.progress) o.progress(static_cast<size_t>(step), static_cast<size_t>(o.steps));
  }
  if (!fs::exists(weights_path, ec)) WriteFrameNet(weights_path, net);
  result.best_validation = best;
  result.weights_path = weights_path;
  return result;
}

}  // namespace geodesc
