#include "describe/pipelined_extraction.h"

#include <future>

#include "util/timer.h"

namespace geodesc {

PipelineTimings ExtractPipelined(FeatureExtractor& extractor, size_t count,
                                 const std::function<cv::Mat(size_t)>& load,
                                 const std::function<void(size_t, FeatureSet&&)>& sink) {
  PipelineTimings t;
  Timer wall;
  struct Loaded {
    PreparedImage prepared;
    double load_seconds = 0;
  };
  const FeatureExtractor& preparer = extractor;
  auto prepare = [&](size_t i) {
    Timer timer;
    cv::Mat gray = load(i);
    Loaded l;
    l.load_seconds = timer.Seconds();
    l.prepared = preparer.Prepare(gray);
    return l;
  };
  std::future<Loaded> next;
  if (count > 0) next = std::async(std::launch::async, prepare, size_t{0});
  for (size_t i = 0; i < count; ++i) {
    Loaded current = next.get();
    if (i + 1 < count) next = std::async(std::launch::async, prepare, i + 1);
    t.load += current.load_seconds;
    FeatureSet f = extractor.Finish(std::move(current.prepared));
    const ExtractionTimings& s = extractor.timings();
    t.stages.detection += s.detection;
    t.stages.frames += s.frames;
    t.stages.pyramid += s.pyramid;
    t.stages.cropping += s.cropping;
    t.stages.inference += s.inference;
    Timer timer;
    sink(i, std::move(f));
    t.sink += timer.Seconds();
  }
  t.wall = wall.Seconds();
  return t;
}

}  // namespace geodesc
