// The two-nearest-neighbour search of matching as LibTorch tensor operations,
// so that it runs where the network runs: on a CUDA GPU when there is one.
// On the CPU the blocked Eigen search of matching/matcher.h is faster (it fuses
// the top-2 scan into the product; bench match measures both), so
// NeighbourSearchFor() hands out this one only for a GPU.
#pragma once

#include <opencv2/core.hpp>

#include "matching/matcher.h"
#include "network/descriptor_network.h"

namespace geodesc {

// The same table as TwoNearestNeighbours() (squared L2 distances) computed on
// `device` (kAuto: CUDA if available, else CPU): A rows in blocks of products
// with all of B, a top-2 per block row and a running top-2 per column. A block
// holds at most `block_elements` distances (256 MB of floats by default).
// Equal distances may pick another index than the CPU search does.
NeighbourTable TwoNearestNeighboursOnDevice(const cv::Mat& a, const cv::Mat& b, Device device,
                                            int64_t block_elements = int64_t{1} << 26);

// The neighbour search matching should use with `device`: empty (the CPU
// search) unless `device` resolves to a CUDA GPU. kCuda without one is an Error.
NeighbourSearch NeighbourSearchFor(Device device);

// "cuda" or "cpu": where `device` resolves on this machine.
std::string MatchingDeviceName(Device device);

}  // namespace geodesc
