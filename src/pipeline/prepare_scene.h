// `geodesc prepare`: a photo collection -> a prepared training scene (paper
// §3.2-3.4). Steps, each resumable (a killed run continues where it stopped):
//   1. features + matches with our own SIFT (the keypoints extraction uses, so
//      training and test patches share conventions) -> COLMAP database;
//   2. colmap matches_importer (verification) + colmap mapper -> sparse model
//      (or a given --sparse model, whose observations are tied to our SIFT
//      keypoints by position);
//   3. observations with large reprojection errors dropped; Delaunay
//      visibility filter; normals; patch and image similarities; match sets;
//   4. every kept observation cropped with the extraction's patch sampler,
//      and again wider (crops.bin), with its point's plane as its image sees
//      it, for training keypoint frames;
//   5. dataset files, summary.json and PNG sheets to look at.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "features/sift_detector.h"
#include "util/progress.h"

namespace geodesc {

struct PrepareOptions {
  std::string images;              // image directory
  std::string work;                // work directory (database, sparse model, dataset)
  std::string sparse;              // optional existing COLMAP model (bin or txt)
  std::string name;                // scene name; default: the image directory's parent name
  std::string pairs = "auto";      // see SelectImagePairs
  SiftDetectorOptions detector;
  double window_k = 0;             // 0: the default model's (DefaultModelWindowK: 21.21 for the shipped one)
  double level_blur = 1.0;         // PatchSamplerOptions::level_blur (0.5: the reference's half_sigma)
  double max_reprojection_px = 2.0;
  double max_image_similarity = 0.85;
  int min_pair_matches = 16;       // image pairs sharing fewer kept points are left out
  // Wide crops (crops.bin) for training keypoint frames: crop_size^2 pixels over
  // crop_span x the patch's window, in the detected frame. sqrt(2): the window
  // turned by any angle stays inside. 96 px over it are 0.31 sigma a pixel, the
  // frame stage's 0.32 (FrameNetworkSampler). 0: none (the index still has the planes).
  int crop_size = 96;
  double crop_span = 1.4142135623730951;
  bool force = false;              // redo the dataset step even if it exists
  std::function<void(const std::string&)> log;
  void Check() const;
};

// Returns the summary (also written to <work>/dataset/summary.json).
nlohmann::json PrepareScene(const PrepareOptions& options);

}  // namespace geodesc
