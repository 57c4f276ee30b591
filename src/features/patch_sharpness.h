// How sharp a patch is, as the network sees it: the mean squared 4-neighbour
// Laplacian of the standardised patch (zero mean, unit std), interior pixels.
// Training patches and benchmark patches should be alike in this; the training
// study found training patches several times blurrier.
#pragma once

#include <cstdint>

namespace geodesc {

// `patch`: size x size uint8, row-major. 0 for a flat patch.
double PatchSharpness(const uint8_t* patch, int size);

}  // namespace geodesc
