// Writing what the CLI writes, from Python: hloc's features.h5
// (HlocFeatureWriter, as `extract --hloc`) and a COLMAP database with matches
// (colmap_export, as the `colmap-export` command).
#include <pybind11/stl.h>

#include "bindings.h"
#include "features/hloc_feature_file.h"
#include "matching/pair_matcher.h"
#include "pipeline/colmap_export.h"
#include "pipeline/reconstruction_path.h"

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
                      const std::string& descriptor, const py::object& ratio, bool mutual,
                      const std::string& pairs, bool single_camera, int min_matches, const std::string& hloc_features,
                      const std::string& hloc_matches) {
  ColmapExportOptions o;
  o.extraction.kind = ParseDescriptorKind(descriptor);
  o.extraction.model_path = model.value_or("");
  o.extraction.detector.max_keypoints = max_keypoints;
  o.extraction.network.device = ParseDevice(device);
  o.extraction.network.precision = ParsePrecision(precision);
  const RatioTestOptions ratio_test = RatioFrom(ratio);  // ValueError before the model file is read
  o.matching.ratio = ratio_test.Resolve(WithFileErrors([&] { return DefaultMatchingRatio(o.extraction); }));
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

// COLMAP options from Python: "Section.name=value" strings, or a dict {"Section.name": value}.
colmap::ColmapOptionList ColmapOptionsFrom(const py::object& options, const std::string& section) {
  colmap::ColmapOptionList list;
  if (options.is_none()) return list;
  try {
    if (py::isinstance<py::dict>(options)) {
      for (const auto& [name, value] : options.cast<py::dict>())
        list.emplace_back(py::str(name).cast<std::string>(), py::str(value).cast<std::string>());
    } else {
      for (const py::handle& item : options) list.push_back(colmap::ParseColmapOption(py::str(item).cast<std::string>()));
    }
    colmap::CheckColmapOptions(list, section);
  } catch (const Error& e) {
    throw py::value_error(e.what());
  }
  return list;
}

py::dict ModelDict(const ReconstructedModel& m) {
  py::dict d;
  d["dir"] = m.dir;
  d["images"] = m.images;
  d["points"] = m.statistics.num_points3D;
  d["observations"] = m.statistics.num_observations;
  d["mean_track_length"] = m.statistics.mean_track_length;
  d["mean_reprojection_error"] = m.statistics.mean_reprojection_error;
  return d;
}

// geodesc reconstruct: the reconstruction path's defaults, or the paper's protocol.
py::dict Reconstruct(const std::string& images, const std::string& out, const std::optional<std::string>& model,
                     const std::string& descriptor, bool paper_protocol, const py::object& ratio,
                     const std::optional<int>& max_keypoints, const std::optional<bool>& pair_gate,
                     const std::optional<bool>& guided, const std::optional<bool>& refine, bool single_camera,
                     const std::string& pairs, const py::object& mapper_options,
                     const py::object& verification_options, const std::string& device, bool overwrite) {
  const RatioTestOptions ratio_test = RatioFrom(ratio);  // ValueError before any work
  ReconstructionPathOptions o = paper_protocol ? PaperProtocol() : ReconstructionPathDefaults();
  o.export_options.extraction.kind = ParseDescriptorKind(descriptor);
  o.export_options.extraction.model_path = model.value_or("");
  o.export_options.extraction.network.device = ParseDevice(device);
  if (max_keypoints) o.export_options.extraction.detector.max_keypoints = *max_keypoints;
  // No ratio: the descriptor's own, except in the paper's protocol (none).
  o.export_options.matching.ratio = ratio_test.Resolve(
      paper_protocol ? 0.0f : WithFileErrors([&] { return DefaultMatchingRatio(o.export_options.extraction); }));
  if (pair_gate) o.export_options.verification.gate.enabled = *pair_gate;
  if (guided) o.export_options.verification.guided = *guided;
  if (refine) o.reconstruction.refine = *refine;
  o.export_options.single_camera = single_camera;
  o.export_options.pairs = pairs;
  o.reconstruction.mapper = ColmapOptionsFrom(mapper_options, "Mapper");
  o.reconstruction.verification =
      colmap::MergedColmapOptions(o.reconstruction.verification, ColmapOptionsFrom(verification_options, "SiftMatching"));
  try {
    o.Check();
  } catch (const Error& e) {
    throw py::value_error(e.what());
  }
  ReconstructionPathResult r;
  {
    py::gil_scoped_release release;
    r = WithFileErrors([&] { return RunReconstructionPath(images, out, o, overwrite); });
  }
  const std::vector<std::string> summary = DescribeReconstructionPath(r);
  if (!r.ok()) {
    std::string message = images + ": no model (" + r.failure + ")";
    for (const std::string& line : summary) message += "\n" + line;
    throw FileError(message);
  }
  const colmap::ModelStatistics& st = r.model.statistics;
  py::dict d;
  d["database"] = r.database;
  d["model_dir"] = r.model.dir;
  d["picture"] = r.picture;
  d["images"] = r.features.images.size();
  d["registered_images"] = st.num_registered_images;
  d["points"] = st.num_points3D;
  d["observations"] = st.num_observations;
  d["mean_track_length"] = st.mean_track_length;
  d["mean_reprojection_error"] = st.mean_reprojection_error;
  py::list models;
  for (const ReconstructedModel& m : r.models) models.append(ModelDict(m));
  d["models"] = models;
  d["unregistered"] = r.unregistered;
  d["no_verified_partner"] = r.graph.isolated;
  d["pairs_refused_by_gate"] = r.features.pairs_gated_out;
  d["summary"] = summary;
  d["keypoints"] = r.features.keypoints;
  d["matches"] = r.features.matches;
  d["seconds"] = r.features.extract_seconds + r.features.match_seconds + r.timings.verification + r.timings.mapping +
                 r.timings.refinement;
  return d;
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
the pairs (mutual NN + ratio: None the descriptor's ratio, False none, else a
threshold in (0, 1)) and writes a
COLMAP 3.8 database (keypoints, uint8 descriptors, raw matches) and
<database>.pairs.txt, ready for `colmap matches_importer` and `colmap mapper`;
optionally also hloc's features.h5 / matches.h5. Returns a dict of counts.
Raises OSError with the CLI's message (a missing folder, an unreadable image,
an unwritable database), ValueError for bad options.
)doc");
  m.def("reconstruct", &Reconstruct, py::arg("images"), py::arg("out"), py::arg("model") = py::none(),
        py::arg("descriptor") = "geodesc", py::arg("paper_protocol") = false, py::arg("ratio") = py::none(),
        py::arg("max_keypoints") = py::none(), py::arg("pair_gate") = py::none(), py::arg("guided") = py::none(),
        py::arg("refine") = py::none(), py::arg("single_camera") = false, py::arg("pairs") = "exhaustive",
        py::arg("mapper_options") = py::none(), py::arg("verification_options") = py::none(),
        py::arg("device") = "auto", py::arg("overwrite") = false, R"doc(
`geodesc reconstruct`: photos to sparse models. Extracts and matches every
image of `images`, writes <out>/database.db, runs COLMAP's verification and
mapper (and refinement) into <out>/sparse, draws the largest model into
<out>/model.png, and returns a dict: database, model_dir (the largest model),
picture, images, registered_images, points, observations, mean_track_length,
mean_reprojection_error (of the largest model), models (every model: dir,
images, points, observations, ...), unregistered, no_verified_partner,
pairs_refused_by_gate, summary (the CLI's summary lines), keypoints, matches,
seconds.
Defaults: the reconstruction path's (README "Reconstruction"); paper_protocol=True
gives the paper's ETH protocol. None keeps the default of ratio,
max_keypoints, pair_gate, guided, refine. single_camera, pairs ("exhaustive",
"sequential:N", "auto" or a pairs file) as the CLI's flags; mapper_options and
verification_options: COLMAP options as ["Mapper.name=value", ...] or
{"Mapper.name": value} (--mapper-option, --verification-option). Needs
`colmap` on PATH. OSError for a missing folder, fewer than 2 images, an
earlier run in `out` (unless overwrite), or when no model could be made (its
message carries the summary: which images have no verified partner, what to
try); ValueError for bad options.
)doc");
}

}  // namespace geodesc::python
