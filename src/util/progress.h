// Progress reporting. Library functions take a ProgressCallback and never draw
// anything themselves; the CLI passes a ProgressBar (which draws on stderr).
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <mutex>
#include <string>

namespace geodesc {

// Called with (items done, items total). May be called from worker threads.
using ProgressCallback = std::function<void(size_t done, size_t total)>;

// A text progress bar with rate and ETA, drawn on stderr only when stderr is a
// terminal (or always when `force` is set), at most ~10 times a second.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label, bool force = false);
  ~ProgressBar();
  void Update(size_t done, size_t total);
  void Finish();
  ProgressCallback callback();

 private:
  std::string label_;
  bool enabled_;
  bool finished_ = false;
  size_t last_done_ = 0, last_total_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mutex_;
  void Draw(size_t done, size_t total, bool final);
};

}  // namespace geodesc
