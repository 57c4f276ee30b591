// Writes a small seed corpus per fuzz target into <out>/<target>/, using the
// project's own writers, so the fuzzers start from valid files of every kind
// the readers accept. Deterministic: the same seeds on every machine.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <sqlite3.h>

#include "colmap/database.h"
#include "colmap/sparse_model.h"
#include "dataset/scene_dataset.h"
#include "evaluation/hpatches_csv.h"
#include "features/feature_file.h"
#include "matching/match_file.h"
#include "retrieval/vlad.h"
#include "fuzz_support.h"
#include "network/model_file.h"
#include "network/torch_state_dict.h"
#include "util/atomic_file.h"
#include "util/checksum.h"

namespace fs = std::filesystem;
using namespace geodesc;

namespace {

std::string out_root;

void Seed(const std::string& target, const std::string& name, const std::string& bytes) {
  fs::create_directories(out_root + "/" + target);
  std::ofstream(out_root + "/" + target + "/" + name, std::ios::binary) << bytes;
}
void SeedFile(const std::string& target, const std::string& name, const std::string& path) {
  Seed(target, name, ReadFileText(path));
}

void ModelSeeds(const std::string& tmp) {
  ModelFile tiny;  // parses, fails L2-Net validation: exercises the header and tensor table
  tiny.tensors["conv0.weight"] = {{2, 1, 3, 3}, std::vector<float>(18, 0.25f)};
  tiny.tensors["bn0.running_var"] = {{2}, {1.0f, 2.0f}};
  WriteModelFile(tmp + "/tiny.gdm", tiny, false);
  SeedFile("model_file", "tiny-f32.gdm", tmp + "/tiny.gdm");
  WriteModelFile(tmp + "/tiny16.gdm", tiny, true);
  SeedFile("model_file", "tiny-f16.gdm", tmp + "/tiny16.gdm");
  ModelFile full;  // a complete, valid l2net-v1 model (deterministic values)
  for (const auto& [name, shape] : L2NetTensorShapes()) {
    TensorData t{shape, {}};
    t.values.resize(static_cast<size_t>(t.numel()));
    for (size_t i = 0; i < t.values.size(); ++i) t.values[i] = 0.001f * float(int(i % 97) - 48);
    if (name.find("running_var") != std::string::npos)
      for (float& v : t.values) v = 1.0f;
    full.tensors[name] = t;
  }
  WriteModelFile(tmp + "/full.gdm", full, true);
  SeedFile("model_file", "l2net-f16.gdm", tmp + "/full.gdm");
}

void MatchAndCodebookSeeds(const std::string& tmp) {
  WriteMatchFile(tmp + "/empty.gdmatches", {});
  SeedFile("match_file", "empty.gdmatches", tmp + "/empty.gdmatches");
  WriteMatchFile(tmp + "/two.gdmatches", {{"a.jpg", "b.jpg", {{0, 1, 0.5f}, {3, 2, 0.25f}}}, {"a.jpg", "c.jpg", {}}});
  SeedFile("match_file", "two-pairs.gdmatches", tmp + "/two.gdmatches");
  VladCodebook c;
  c.centers = cv::Mat::eye(4, 8, CV_32F);
  c.model_id = "seed";
  WriteVladCodebook(tmp + "/c.gdv", c);
  SeedFile("vlad_codebook", "eye4x8.gdv", tmp + "/c.gdv");
}

void FeatureSeeds(const std::string& tmp) {
  FeatureSet empty;
  empty.kind = DescriptorKind::kSift;
  WriteFeatureFile(tmp + "/e.gdf", empty);
  SeedFile("feature_file", "empty-sift.gdf", tmp + "/e.gdf");
  FeatureSet f;
  f.image_width = 64;
  f.image_height = 48;
  f.model_id = "0123456789abcdef";
  for (int i = 0; i < 3; ++i) f.keypoints.push_back({10.f + i, 20.f, 2.f, 0.5f, 0.01f, 1 | (i << 8)});
  f.descriptors = cv::Mat(3, 128, CV_32F, cv::Scalar(1.0 / std::sqrt(128.0)));
  WriteFeatureFile(tmp + "/f.gdf", f);
  SeedFile("feature_file", "geodesc-f32.gdf", tmp + "/f.gdf");
  f.descriptors = cv::Mat(3, 128, CV_8U, cv::Scalar(140));
  WriteFeatureFile(tmp + "/q.gdf", f);
  SeedFile("feature_file", "geodesc-u8.gdf", tmp + "/q.gdf");
  f.description = {5, 0.25f, FrameMethod::kBaumberg};  // pooled, affine: the header's description fields set
  f.keypoints[1].shape_xx = 2, f.keypoints[1].shape_xy = 0.5f, f.keypoints[1].shape_yy = 0.625f;  // det 1
  WriteFeatureFile(tmp + "/p.gdf", f);
  SeedFile("feature_file", "geodesc-pooled-affine.gdf", tmp + "/p.gdf");
  f.description = {1, 0, FrameMethod::kAffNetOriNet};
  WriteFeatureFile(tmp + "/a.gdf", f);
  SeedFile("feature_file", "geodesc-affnet-orinet.gdf", tmp + "/a.gdf");
  // The same as version 1 wrote it (flags at 48, 24-byte keypoints), for the old reader path.
  std::vector<uint8_t> b = ReadFileBytes(tmp + "/p.gdf");
  const uint32_t version = 1, flags = 1;
  std::memcpy(b.data() + 8, &version, 4);
  std::memcpy(b.data() + 48, &flags, 4);
  for (size_t i = f.size(); i-- > 0;)  // drop each record's 12 shape bytes, last first
    b.erase(b.begin() + 128 + 36 * i + 24, b.begin() + 128 + 36 * i + 36);
  const uint64_t sum = Fnv1a64(b.data(), b.size() - 8);
  std::memcpy(b.data() + b.size() - 8, &sum, 8);
  Seed("feature_file", "geodesc-pooled-affine-v1.gdf", std::string(b.begin(), b.end()));
}

void SceneSeeds(const std::string& tmp) {
  SceneDataset s;
  s.name = "seed";
  s.images = {"a.jpg", "b.jpg"};
  s.window_k = 12;
  s.records = {{0, 0, 10, 10, 2, 0}, {1, 0, 12, 11, 2, 0.1f}, {0, 1, 30, 5, 3, 1}};
  ImagePairSet p{0, 1, 0.6f, false, {{0, 1, 0.6f}}};
  s.pairs = {p};
  std::vector<uint8_t> pixels(3 * 32 * 32);
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<uint8_t>(i * 7);
  WriteSceneDataset(tmp + "/scene", s, pixels);
  SeedFile("scene_index", "index.bin", tmp + "/scene/index.bin");
  SeedFile("patch_file", "patches.bin", tmp + "/scene/patches.bin");
  // Version 2: patch planes and frames, and wide crops.
  SceneDataset g = s;
  g.geometry = {{{900, 10, -5, 880}, {2, 0, 0, 2}, 0.001f}, {{850, 40, 0, 700}, {1.99f, -0.2f, 0.2f, 1.99f}, 0.02f},
                {{0, 0, 0, 0}, {3, 0, 0, 3}, 0}};
  g.crop_size = 8;
  g.crop_span = 1.4142135623730951;
  g.crop_blur = 0.25;
  WriteSceneDataset(tmp + "/scene2", g, pixels, std::vector<uint8_t>(3 * 8 * 8, 17));
  SeedFile("scene_index", "index-v2.bin", tmp + "/scene2/index.bin");
  SeedFile("patch_file", "crops.bin", tmp + "/scene2/crops.bin");
  s.pairs.clear();
  s.records.resize(1);
  pixels.resize(32 * 32);
  WriteSceneDataset(tmp + "/scene1", s, pixels);
  SeedFile("scene_index", "index-one.bin", tmp + "/scene1/index.bin");
  SeedFile("patch_file", "patches-one.bin", tmp + "/scene1/patches.bin");
}

colmap::SparseModel SeedModel() {
  colmap::SparseModel m;
  colmap::Camera c1 = colmap::DefaultSimpleRadialCamera(64, 48);
  c1.camera_id = 1;
  colmap::Camera c2{2, colmap::kOpenCV, 64, 48, {50, 51, 32, 24, 0.01, -0.01, 0.001, 0.001}};
  m.cameras[1] = c1;
  m.cameras[2] = c2;
  for (uint32_t id = 1; id <= 2; ++id) {
    colmap::Image im;
    im.image_id = id;
    im.camera_id = id;
    im.name = "img" + std::to_string(id) + ".jpg";
    im.tvec = Eigen::Vector3d(0.1 * id, 0, 0);
    im.points2D = {{Eigen::Vector2d(10, 12), 1}, {Eigen::Vector2d(20, 30), -1}, {Eigen::Vector2d(5, 6), 2}};
    m.images[id] = im;
  }
  for (int64_t pid = 1; pid <= 2; ++pid) {
    colmap::Point3D p;
    p.point3D_id = pid;
    p.xyz = Eigen::Vector3d(0.1 * pid, 0.2, 3);
    p.rgb = {10, 20, 30};
    p.error = 0.5;
    p.track = {{1, pid == 1 ? 0u : 2u}, {2, pid == 1 ? 0u : 2u}};
    m.points3D[pid] = p;
  }
  return m;
}

void SparseSeeds(const std::string& tmp) {
  colmap::SparseModel m = SeedModel();
  for (auto format : {colmap::ModelFormat::kBinary, colmap::ModelFormat::kText}) {
    const bool bin = format == colmap::ModelFormat::kBinary;
    const std::string dir = tmp + (bin ? "/sparse-bin" : "/sparse-txt"), ext = bin ? ".bin" : ".txt";
    colmap::WriteSparseModel(m, dir, format);
    std::string joined;
    for (const char* n : {"cameras", "images", "points3D"}) {
      if (!joined.empty()) joined += fuzz::kPartSeparator;
      joined += ReadFileText(dir + "/" + n + ext);
    }
    Seed(bin ? "sparse_binary" : "sparse_text", "model" + ext, joined);
  }
}

void DatabaseSeeds(const std::string& tmp) {
  const std::string path = tmp + "/seed.db";
  {
    colmap::Database db = colmap::Database::Create(path);
    uint32_t cam = db.AddCamera(colmap::DefaultSimpleRadialCamera(64, 48));
    for (uint32_t i = 1; i <= 3; ++i) {
      db.AddImage("img" + std::to_string(i) + ".jpg", cam, i);
      Keypoints k = {{1.f * i, 2.f, 1.5f, 0.3f, 0, 0}, {5.f, 6.f * i, 2.f, 0.1f, 0, 0}};
      db.WriteKeypoints(i, k);
      std::vector<uint8_t> d(2 * 128, static_cast<uint8_t>(i));
      db.WriteDescriptors(i, d.data(), 2, 128);
    }
    db.WriteMatches(1, 2, {{0, 1}, {1, 0}});
    db.WriteMatches(3, 2, {{1, 1}});
    colmap::TwoViewGeometry g;
    g.config = colmap::kCalibrated;
    g.inlier_matches = {{0, 1}};
    g.F = Eigen::Matrix3d::Identity();
    g.H = Eigen::Matrix3d::Identity();
    db.WriteTwoViewGeometry(1, 2, g);
    db.Close();
  }
  SeedFile("colmap_database", "seed.db", path);
  {  // image 3's 12 floats as 3 keypoints of older geodesc's 4 columns
    sqlite3* raw = nullptr;
    int rc = sqlite3_open(path.c_str(), &raw);
    if (rc == SQLITE_OK)
      rc = sqlite3_exec(raw, "UPDATE keypoints SET rows = 3, cols = 4 WHERE image_id = 3", nullptr, nullptr, nullptr);
    sqlite3_close(raw);
    Check(rc == SQLITE_OK, path + ": could not rewrite keypoints as 4 columns");
  }
  SeedFile("colmap_database", "seed-4-columns.db", path);
}

void HomographySeeds() {
  cv::Mat H = (cv::Mat_<double>(3, 3) << 0.9, 0.1, 5, -0.1, 0.95, 3, 1e-5, 2e-5, 1);
  for (const char* ext : {".xml", ".yml"}) {
    cv::FileStorage fs(ext, cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "H1to2" << H;
    Seed("homography", std::string("H") + ext, fs.releaseAndGetString());
  }
  Seed("homography", "H1to2p", "0.9 0.1 5\n-0.1 0.95 3\n1e-5 2e-5 1\n");
}

void ImageSeeds() {
  cv::Mat gray(24, 32, CV_8U), color(20, 20, CV_8UC3), rgba(18, 18, CV_8UC4), deep(17, 19, CV_16U);
  cv::randu(gray, 0, 255);
  cv::randu(color, 0, 255);
  cv::randu(rgba, 0, 255);
  cv::randu(deep, 0, 65535);
  struct S { const char* name; const char* ext; cv::Mat m; };
  for (const S& s : {S{"gray.png", ".png", gray}, S{"color.png", ".png", color}, S{"rgba.png", ".png", rgba},
                     S{"deep.png", ".png", deep}, S{"gray.jpg", ".jpg", gray}, S{"color.jpg", ".jpg", color},
                     S{"gray.bmp", ".bmp", gray}, S{"gray.pgm", ".pgm", gray}, S{"color.ppm", ".ppm", color},
                     S{"deep.tif", ".tif", deep}, S{"color.webp", ".webp", color}, S{"tiny.png", ".png", gray(cv::Rect(0, 0, 1, 1))}}) {
    std::vector<uint8_t> buf;
    if (!cv::imencode(s.ext, s.m, buf)) continue;  // a codec this OpenCV lacks
    Seed("image_decode", s.name, std::string(buf.begin(), buf.end()));
  }
}

// A descriptor CSV (float and integer), then a two-patch 65-pixel stack.
void HPatchesSeeds(const std::string& tmp) {
  cv::Mat f = (cv::Mat_<float>(2, 3) << 0.5f, -0.25f, 1e-3f, 3.0f, 0.0f, -7.5f);
  cv::Mat u = (cv::Mat_<uint8_t>(2, 3) << 0, 128, 255, 1, 2, 3);
  cv::Mat stack(130, 65, CV_8U);
  cv::randu(stack, 0, 255);
  std::vector<uint8_t> png;
  cv::imencode(".png", stack, png);
  const std::string image(png.begin(), png.end());
  for (const auto& [name, m] : {std::pair<std::string, cv::Mat>{"float", f}, {"uint8", u}}) {
    WriteDescriptorCsv(tmp + "/" + name + ".csv", m);
    Seed("hpatches", name, ReadFileText(tmp + "/" + name + ".csv") + fuzz::kPartSeparator + image);
  }
}

}  // namespace

// Legacy torch.save state dicts: TFeat's shapes (small values) and a tiny one.
void StateDictSeeds() {
  StateDict tiny;
  tiny["w"] = {{2, 3}, {1, 2, 3, 4, 5, 6}};
  tiny["b"] = {{}, {0.5f}};
  const std::vector<uint8_t> a = LegacyTorchStateDictBytes(tiny);
  Seed("torch_state_dict", "tiny.params", std::string(a.begin(), a.end()));
  StateDict tfeat;
  tfeat["features.1.weight"] = {{32, 1, 7, 7}, std::vector<float>(32 * 49, 0.01f)};
  tfeat["features.1.bias"] = {{32}, std::vector<float>(32, 0.0f)};
  tfeat["descr.0.bias"] = {{128}, std::vector<float>(128, 0.1f)};
  const std::vector<uint8_t> b = LegacyTorchStateDictBytes(tfeat);
  Seed("torch_state_dict", "tfeat-like.params", std::string(b.begin(), b.end()));
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_seed_corpora OUT_DIR\n";
    return 2;
  }
  out_root = argv[1];
  const std::string tmp = fuzz::ScratchDir();
  try {
    ModelSeeds(tmp);
    FeatureSeeds(tmp);
    MatchAndCodebookSeeds(tmp);
    SceneSeeds(tmp);
    SparseSeeds(tmp);
    DatabaseSeeds(tmp);
    HomographySeeds();
    ImageSeeds();
    HPatchesSeeds(tmp);
    StateDictSeeds();
  } catch (const std::exception& e) {
    std::cerr << "make_seed_corpora: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
