#include "training/training_curves.h"

#include <cmath>
#include <cstdlib>
#include <deque>
#include <sstream>

#include "matching/match_visualization.h"  // WriteImageAtomic
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/line_plot.h"

namespace geodesc {

std::vector<double> TrailingMean(const std::vector<double>& values, int window) {
  Check(window >= 1, "TrailingMean: window must be >= 1");
  std::vector<double> out(values.size(), NAN);
  std::deque<double> last;
  double sum = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i])) {
      last.push_back(values[i]);
      sum += values[i];
      if (static_cast<int>(last.size()) > window) { sum -= last.front(); last.pop_front(); }
    }
    if (!last.empty()) out[i] = sum / static_cast<double>(last.size());
  }
  return out;
}

void DrawTrainingCurves(const std::string& csv_path, const std::string& png_path, int window) {
  std::istringstream in(ReadFileText(csv_path));
  std::string line;
  std::getline(in, line);  // header: step,loss,e1,e2,lr,patches_per_s,val_fpr95,val_accuracy
  std::vector<double> step, loss, e1, e2;
  PlotSeries fpr{"FPR95 (%)", {}, {}}, acc{"match-set top-1 (%)", {}, {}};
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream fields(line);
    std::string f;
    while (std::getline(fields, f, ',')) v.push_back(f.empty() ? NAN : std::atof(f.c_str()));
    while (!line.empty() && line.back() == ',' && v.size() < 8) v.push_back(NAN);  // getline drops a trailing empty field
    if (v.size() < 8) continue;
    step.push_back(v[0]); loss.push_back(v[1]); e1.push_back(v[2]); e2.push_back(v[3]);
    if (std::isfinite(v[6])) { fpr.x.push_back(v[0]); fpr.y.push_back(100 * v[6]); }
    if (std::isfinite(v[7])) { acc.x.push_back(v[0]); acc.y.push_back(100 * v[7]); }
  }
  const std::string mean = " (mean of " + std::to_string(window) + " steps)";
  // Log axis: zero means (a run without E2, a loss at exactly 0) are left out.
  std::vector<PlotSeries> losses;
  auto add = [&](const std::string& label, const std::vector<double>& v) {
    PlotSeries p{label + mean, step, TrailingMean(v, window)};
    bool any = false;
    for (double& y : p.y) {
      if (!(y > 0)) y = NAN;
      any = any || std::isfinite(y);
    }
    if (any) losses.push_back(std::move(p));
  };
  add("loss", loss);
  add("E1 / structured", e1);
  add("E2", e2);
  PlotOptions a{"training loss", "step", "", 900, 360, true};
  PlotOptions b{"validation on the held-out scenes: match-set top-1 (%)", "step", "", 900, 260, false};
  PlotOptions c{"validation on the held-out scenes: FPR95 (%)", "step", "", 900, 260, false};
  WriteImageAtomic(png_path, StackPlots({DrawLinePlot(losses, a), DrawLinePlot({acc}, b), DrawLinePlot({fpr}, c)}));
}

}  // namespace geodesc
