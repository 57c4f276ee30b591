#include "util/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace geodesc {

ProgressBar::ProgressBar(std::string label, bool force)
    : label_(std::move(label)),
      enabled_(force || ::isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() { Finish(); }

ProgressCallback ProgressBar::callback() {
  return [this](size_t done, size_t total) { Update(done, total); };
}

void ProgressBar::Update(size_t done, size_t total) {
  std::lock_guard<std::mutex> lock(mutex_);
  last_done_ = done;
  last_total_ = total;
  auto now = std::chrono::steady_clock::now();
  if (done < total && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  Draw(done, total, false);
}

void ProgressBar::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (last_total_ > 0) Draw(last_done_, last_total_, true);
}

void ProgressBar::Draw(size_t done, size_t total, bool final) {
  if (!enabled_ || total == 0) return;
  double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double frac = static_cast<double>(done) / static_cast<double>(total);
  const int width = 30;
  int filled = static_cast<int>(std::lround(frac * width));
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(width, '.');
  double rate = elapsed > 0 ? done / elapsed : 0.0;
  double eta = rate > 0 ? (total - done) / rate : 0.0;
  std::fprintf(stderr, "\r%s [%s] %zu/%zu %.1f/s ETA %.0fs   ", label_.c_str(), bar.c_str(), done,
               total, rate, eta);
  if (final) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace geodesc
