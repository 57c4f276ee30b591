#include "util/process_threads.h"

#include <omp.h>

#include <opencv2/core/utility.hpp>

namespace geodesc {

void LimitProcessThreads(int threads) {
  if (threads <= 0) return;
  omp_set_num_threads(threads);
  cv::setNumThreads(threads);
}

}  // namespace geodesc
