// geodesc.Model: a .gdm model file's metadata and card, read without
// building the network (network/model_file.h).
#include "bindings.h"
#include "network/model_file.h"

namespace geodesc::python {

namespace {

struct Model {
  std::string path;
  ModelFile file;
};

Model OpenModel(const std::optional<std::string>& path) {
  Model m;
  m.path = path.value_or(DefaultModelPath());
  if (m.path.empty()) throw FileError("no model file: the shipped models/geodesc.gdm was not found (set GEODESC_MODEL)");
  m.file = WithFileErrors([&] { return ReadModelFile(m.path); });
  m.file.tensors.clear();  // only the metadata is kept
  return m;
}

}  // namespace

void RegisterModel(py::module_& m) {
  py::class_<Model>(m, "Model", R"doc(
A .gdm model file's metadata (`geodesc info`): Model(path=None), None for the
shipped model. OSError if the file is missing, truncated or damaged.
Attributes: path, id (the checksum feature files record), name, steps (training
steps), architecture, window_k (crop window in keypoint sigmas), level_blur,
patch_size, descriptor_dim, standardization, matching_ratio (the calibrated ratio
that match() uses for its features, None if the card has none: then 0.89),
card (the training summary, a dict).
)doc")
      .def(py::init(&OpenModel), py::arg("path") = py::none())
      .def_readonly("path", &Model::path)
      .def_property_readonly("id", [](const Model& x) { return x.file.id; })
      .def_property_readonly("name", [](const Model& x) { return x.file.name(); })
      .def_property_readonly("steps", [](const Model& x) { return x.file.steps(); })
      .def_property_readonly("architecture", [](const Model& x) { return x.file.architecture; })
      .def_property_readonly("window_k", [](const Model& x) { return x.file.window_k; })
      .def_property_readonly("level_blur", [](const Model& x) { return x.file.level_blur; })
      .def_property_readonly("patch_size", [](const Model& x) { return x.file.patch_size; })
      .def_property_readonly("descriptor_dim", [](const Model& x) { return x.file.descriptor_dim; })
      .def_property_readonly("standardization", [](const Model& x) { return x.file.standardization; })
      .def_property_readonly("matching_ratio", [](const Model& x) -> py::object {
        if (x.file.matching_ratio() <= 0) return py::none();
        return py::float_(x.file.matching_ratio());
      })
      .def_property_readonly("card", [](const Model& x) {
        return py::module_::import("json").attr("loads")(x.file.card.dump());
      })
      .def("__repr__", [](const Model& x) {
        return "<geodesc.Model " + x.path + " id " + x.file.id + ", " + std::to_string(x.file.steps()) + " steps>";
      })
      .def_static("default_path", &DefaultModelPath, "The shipped model's path ('' if not found).");
}

}  // namespace geodesc::python
