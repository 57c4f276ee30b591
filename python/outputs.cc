// Writing what the CLI writes, from Python: hloc's features.h5
// (HlocFeatureWriter, as `extract --hloc`) and a COLMAP database with matches
// (colmap_export, as the `colmap-export` command).
#include <pybind11/stl.h>

#include "bindings.h"
#include "features/hloc_feature_file.h"
#include "matching/pair_matcher.h"
#include "pipeline/colmap_export.h"

namespace geodesc::python {

namespace {

// Commits on a clean `with` exit, discards (no file under the name) otherwise.
class HlocWriter {
 public:
  explicit HlocWriter(const std::string& path)
      : writer_(WithFileErrors([&] { return std::make_unique<HlocFeatureWriter>(path); })) {}
  void Add(const std::string& name, const FeatureSet& f) { Open().Add(name, f); }
  void Commit() {
    WithFileErrors([&] { Open().Commit(); });
    writer_.reset();
  }
  void Discard() { writer_.reset(); }

 private:
  HlocFeatureWriter& Open() {
    if (!writer_) throw py::value_error("the features file is already committed or discarded");
    return *writer_;
  }
  std::unique_ptr<HlocFeatureWriter> writer_;
};

py::dict ColmapExport(const std::string& database, const std::string& images, const std::optional<std::string>& model,
                      int max_keypoints, const std::string& device, const std::string& precision,
                      const std::string& descriptor, const std::optional<float>& ratio, bool mutual,
                      const std::string& pairs, bool single_camera, int min_matches, const std::string& hloc_features,
                      const std::string& hloc_matches) {
  ColmapExportOptions o;
  o.extraction.kind = ParseDescriptorKind(descriptor);
  o.extraction.model_path = model.value_or("");
  o.extraction.detector.max_keypoints = max_keypoints;
  o.extraction.network.device = ParseDevice(device);
  o.extraction.network.precision = ParsePrecision(precision);
  o.matching.ratio = ratio.value_or(WithFileErrors([&] { return DefaultMatchingRatio(o.extraction); }));
  o.matching.mutual = mutual;
  o.pairs = pairs;
  o.single_camera = single_camera;
  o.min_matches = min_matches;
  o.hloc_features = hloc_features;
  o.hloc_matches = hloc_matches;
  ColmapExportResult r;
  {
    py::gil_scoped_release release;
    r = WithFileErrors([&] { return ExportToColmap(database, images, o); });
  }
  py::dict out;
  out["images"] = r.images;
  out["keypoints"] = r.keypoints;
  out["pairs_tried"] = r.pairs_tried;
  out["pairs_written"] = r.pairs_written;
  out["matches"] = r.matches;
  out["pairs_path"] = r.pairs_path;
  out["model_id"] = r.model_id;
  out["extract_seconds"] = r.extract_seconds;
  out["match_seconds"] = r.match_seconds;
  return out;
}

}  // namespace

void RegisterOutputs(py::module_& m) {
  py::class_<HlocWriter>(m, "HlocFeatureWriter", R"doc(
Writes hloc's features.h5 (docs/FILE_FORMATS.md), as `geodesc extract --hloc`:
one group per image name with keypoints N x 2, descriptors 128 x N float32
(de-quantised), scores, scales, oris, image_size. The file appears under its
name only when committed:

    with geodesc.HlocFeatureWriter("features.h5") as out:
        out.add("img1.jpg", extractor.extract(image))

OSError if the file cannot be written; ValueError for a name given twice.
)doc")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def("add", &HlocWriter::Add, py::arg("name"), py::arg("features"),
           "Adds one image's Features under `name` (a name with '/' is a nested group).")
      .def("commit", &HlocWriter::Commit, "Closes the file and renames it onto its path.")
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](HlocWriter& w, const py::object& type, const py::object&, const py::object&) {
        if (type.is_none()) w.Commit(); else w.Discard();
      });
  m.def("colmap_export", &ColmapExport, py::arg("database"), py::arg("images"), py::arg("model") = py::none(),
        py::arg("max_keypoints") = 8192, py::arg("device") = "auto", py::arg("precision") = "auto",
        py::arg("descriptor") = "geodesc", py::arg("ratio") = py::none(), py::arg("mutual") = true,
        py::arg("pairs") = "exhaustive", py::arg("single_camera") = false, py::arg("min_matches") = 15,
        py::arg("hloc_features") = "", py::arg("hloc_matches") = "", R"doc(
`geodesc colmap-export`: extracts every image of the folder `images`, matches
the pairs (mutual NN + ratio, default the descriptor's ratio) and writes a
COLMAP 3.8 database (keypoints, uint8 descriptors, raw matches) and
<database>.pairs.txt, ready for `colmap matches_importer` and `colmap mapper`;
optionally also hloc's features.h5 / matches.h5. Returns a dict of counts.
Raises OSError with the CLI's message (a missing folder, an unreadable image,
an unwritable database), ValueError for bad options.
)doc");
}

}  // namespace geodesc::python
