// The public interface of the geodesc library, for programs built against an
// installed geodesc (find_package(geodesc) -> geodesc::geodesc):
//   #include <geodesc/geodesc.h>
// Image -> features (describe/feature_extractor.h), matching and verification
// (matching/pair_matcher.h), pictures, feature files (ours, hloc's) and COLMAP
// databases. Every error is a geodesc::Error with a one-line message.
#pragma once

#include "colmap/database.h"
#include "describe/feature_extractor.h"
#include "describe/quantize.h"
#include "features/feature_file.h"
#include "features/hloc_feature_file.h"
#include "image/image_io.h"
#include "matching/homography_io.h"
#include "matching/match_visualization.h"
#include "matching/pair_matcher.h"
#include "matching/torch/device_neighbours.h"
#include "network/model_file.h"
#include "pipeline/colmap_export.h"
#include "util/error.h"
