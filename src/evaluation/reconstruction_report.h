// The reconstruction study's tables (scripts/reconstruction_study.sh):
// one row per configuration of `geodesc eval sfm`, one change at a time,
// for SIFT and GeoDesc on our path and for COLMAP's own SIFT pipeline, per
// scene, with the ratio of points and observations to COLMAP SIFT's default;
// and the spread of repeated mappings. Part of `geodesc eval report
// --reconstruction`.
#pragma once

#include <string>

namespace geodesc {

// `dir`/rows.txt (the study's rows: "name descriptors flags...", the file the
// script ran) gives the order and the flags; `dir`/<scene>/<row>-<descriptor>.json
// are eval sfm's records. `dir`/CONCLUSION.md, where it exists, follows.
// Throws Error on a folder without rows.txt or on unreadable JSON.
std::string ReconstructionReport(const std::string& dir);

}  // namespace geodesc
