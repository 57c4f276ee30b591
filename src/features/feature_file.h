// The .gdf feature file: one per image, little-endian, readable from NumPy in a
// few lines (docs/FILE_FORMATS.md):
//
//   offset  size  field
//   0       8     magic "GDFEAT\0\1"
//   8       4     u32 format version (2; the reader also takes 1, see below)
//   12      4     u32 N, number of keypoints
//   16      4     u32 D, descriptor dimension
//   20      4     u32 descriptor dtype: 0 = float32, 1 = uint8
//   24      4     u32 descriptor kind: 0 geodesc, 1 sift, 2 rootsift, 3 tfeat, 4 dspsift
//   28      4     u32 image width
//   32      4     u32 image height
//   36      4     float32 the model's calibrated matching ratio (0: unknown; see
//                 DefaultRatio in matching/pair_matcher.h)
//   40      4     u32 domain-size pooling windows (1; 0 in files before 2026-12-23: one window)
//   44      4     float32 the windows' log2 spacing (0 with one window)
//   48      4     u32 frame method, a FrameMethod value (frames/frame_method.h)
//   52      12    reserved (zero)
//   64      64    model id, ASCII, zero-padded (empty for SIFT)
//   128     N*36  keypoints: float32 x, y, scale, orientation, response; int32 octave;
//                 float32 shape_xx, shape_xy, shape_yy
//   ...     N*D*s descriptors, row-major (s = 4 or 1)
//   end-8   8     u64 FNV-1a checksum of all preceding bytes
//
// Version 1 differs in two places: offset 48 holds flags (bit 0: affine
// shapes, read as frames = baumberg) and each keypoint is 24 bytes, without
// the shape (read as the identity: a version 1 file's affine shapes are lost).
#pragma once

#include <string>
#include <vector>

#include "features/feature_set.h"

namespace geodesc {

// The version written; the reader takes this one and version 1.
constexpr uint32_t kFeatureFileVersion = 2;

void WriteFeatureFile(const std::string& path, const FeatureSet& features);  // atomic
FeatureSet ReadFeatureFile(const std::string& path);
// Parses a file's bytes; `name` is used in error messages.
FeatureSet ParseFeatureFile(const uint8_t* data, size_t size, const std::string& name);

// The image names (file names without ".gdf") of the feature files in `dir`,
// sorted as ListImages sorts an image directory; throws Error if there are none.
std::vector<std::string> FeatureDirectoryImages(const std::string& dir);

// True if the file is named *.gdf or starts with the feature-file magic: a
// damaged or empty .gdf is then refused as a feature file (bad magic, empty
// file), not as an unreadable image or model.
bool IsFeatureFile(const std::string& path);

}  // namespace geodesc
