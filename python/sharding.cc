// The sharded pipeline's three steps for geodesc.distributed (Dask) and for
// any other engine: extract_shard, match_pairs_shard and colmap_merge, as the
// CLI's `extract --shard`, `match-pairs --shard` and `colmap-merge`.
#include <pybind11/stl.h>

#include <algorithm>
#include <optional>

#include "bindings.h"
#include "features/feature_file.h"
#include "image/image_io.h"
#include "matching/pair_matcher.h"
#include "pipeline/colmap_merge.h"
#include "pipeline/feature_directory.h"
#include "pipeline/pair_matching.h"
#include "util/process_threads.h"

namespace geodesc::python {

namespace {

Shard ShardFrom(int index, int count) {
  Shard s{index, count};
  s.Check();
  return s;
}

py::dict ExtractShard(const std::string& images, const std::string& out, int index, int count,
                      const std::optional<std::string>& model, int max_keypoints, const std::string& descriptor,
                      const std::string& device, const std::string& precision, int threads,
                      const std::string& frames) {
  LimitProcessThreads(threads);
  FeatureDirectoryOptions o;
  o.extraction.network.threads = threads;
  o.extraction.kind = ParseDescriptorKind(descriptor);
  o.extraction.frames.method = ParseFrameMethod(frames);
  o.extraction.model_path = model.value_or("");
  o.extraction.detector.max_keypoints = max_keypoints;
  o.extraction.network.device = ParseDevice(device);
  o.extraction.network.precision = ParsePrecision(precision);
  o.shard = ShardFrom(index, count);
  o.skip_existing = true;
  o.out_dir = out;
  FeatureDirectoryResult r;
  {
    py::gil_scoped_release release;
    r = WithFileErrors([&] {
      o.images = ListImages(images);
      return ExtractFeatureDirectory(o);
    });
  }
  py::dict d;
  d["assigned"] = r.assigned;
  d["extracted"] = r.extracted;
  d["kept"] = r.kept;
  d["replaced"] = r.replaced;
  d["keypoints"] = r.keypoints;
  d["seconds"] = r.seconds;
  return d;
}

py::dict MatchPairsShard(const std::string& features, const std::string& out, int index, int count,
                         const std::string& pairs, const py::object& ratio, int min_matches,
                         int threads, bool guided) {
  const RatioTestOptions ratio_test = RatioFrom(ratio);  // ValueError, not the files' OSError
  LimitProcessThreads(threads);
  PairMatchingOptions o;
  o.features_dir = features;
  o.pairs = pairs;
  o.min_matches = min_matches;
  o.shard = ShardFrom(index, count);
  o.verification.guided = guided;  // with match-pairs --guided's defaults
  PairMatchingResult r;
  {
    py::gil_scoped_release release;
    r = WithFileErrors([&] {
      // As `match-pairs`: the default ratio is the descriptor's, off the first feature file.
      const FeatureSet first = ReadFeatureFile(FeatureFilePath(features, FeatureDirectoryImages(features).front()));
      o.matching.ratio = ratio_test.Resolve(DefaultRatio(first));
      return MatchPairsToFile(o, out);
    });
  }
  py::dict d;
  d["images"] = r.images;
  d["pairs_assigned"] = r.pairs_assigned;
  d["pairs_written"] = r.pairs_written;
  d["matches"] = r.matches;
  d["seconds"] = r.seconds;
  return d;
}

py::dict ColmapMerge(const std::string& database, const std::string& images, const std::string& features,
                     const std::vector<std::string>& match_files, bool single_camera, int min_matches) {
  ColmapMergeOptions o;
  o.images_dir = images;
  o.features_dir = features;
  o.match_files = match_files;
  o.single_camera = single_camera;
  o.min_matches = min_matches;
  ColmapMergeResult r;
  {
    py::gil_scoped_release release;
    r = WithFileErrors([&] { return MergeIntoColmap(database, o); });
  }
  py::dict d;
  d["images"] = r.images;
  d["keypoints"] = r.keypoints;
  d["pairs"] = r.pairs;
  d["matches"] = r.matches;
  d["pairs_path"] = r.pairs_path;
  d["seconds"] = r.seconds;
  return d;
}

}  // namespace

void RegisterSharding(py::module_& m) {
  m.def("extract_shard", &ExtractShard, py::arg("images"), py::arg("out"), py::arg("index") = 0,
        py::arg("count") = 1, py::arg("model") = py::none(), py::arg("max_keypoints") = 8192,
        py::arg("descriptor") = "geodesc", py::arg("device") = "auto", py::arg("precision") = "auto", py::arg("threads") = 0,
        py::arg("frames") = "default", R"doc(
`geodesc extract --images IMAGES --out OUT --shard INDEX/COUNT`: extracts the
images i with i % count == index of the sorted folder into OUT/<name>.gdf,
keeping valid files made by the same descriptor and model; threads > 0 caps
this process's threads (one per Dask worker thread); frames as
Extractor(frames=...) (for a reconstruction, "sift", as colmap_export's). Returns a dict
of counts (assigned, extracted, kept, replaced, keypoints, seconds).
)doc");
  m.def("match_pairs_shard", &MatchPairsShard, py::arg("features"), py::arg("out"), py::arg("index") = 0,
        py::arg("count") = 1, py::arg("pairs") = "exhaustive", py::arg("ratio") = py::none(),
        py::arg("min_matches") = 15, py::arg("threads") = 0, py::arg("guided") = false, R"doc(
`geodesc match-pairs --features FEATURES --pairs PAIRS --out OUT --shard
INDEX/COUNT [--guided]`: matches the pairs p with p % count == index into the
.gdmatches file OUT (ratio None: the descriptor's default, as colmap-export; False: no ratio
test; else a threshold in (0, 1);
guided: guided matching after each pair's fundamental matrix, as `geodesc reconstruct`).
)doc");
  m.def("colmap_merge", &ColmapMerge, py::arg("database"), py::arg("images"), py::arg("features"),
        py::arg("match_files"), py::arg("single_camera") = false, py::arg("min_matches") = 15, R"doc(
`geodesc colmap-merge`: one COLMAP database (and <database>.pairs.txt) from the
feature files and every shard's match file, written whole or not at all.
)doc");
}

}  // namespace geodesc::python
