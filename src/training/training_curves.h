// A run's curves.png, drawn from its log.csv: the losses as trailing means
// (single steps are too noisy to read) on a log axis, and the held-out top-1
// accuracy and FPR95 each in its own panel, in percent, so that changes of a
// tenth of a point show.
#pragma once

#include <string>
#include <vector>

namespace geodesc {

void DrawTrainingCurves(const std::string& csv_path, const std::string& png_path, int window = 100);

// Mean of the last `window` finite values up to each index (fewer at the start;
// NaN where there are none yet).
std::vector<double> TrailingMean(const std::vector<double>& values, int window);

}  // namespace geodesc
