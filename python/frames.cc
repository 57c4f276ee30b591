// geodesc.FrameNetwork: the AffNet / OriNet networks of the frame stage on
// patches given from Python, the library's FrameNetwork itself, so that tests
// can hold them against an independent implementation of the authors'
// architecture.
#include <pybind11/stl.h>

#include "bindings.h"
#include "frames/frame_estimator.h"
#include "network/frame_network.h"

namespace geodesc::python {

namespace {

FrameNetworkKind KindFrom(const std::string& name) {
  if (name == "affnet") return FrameNetworkKind::kAffNet;
  if (name == "orinet") return FrameNetworkKind::kOriNet;
  throw py::value_error("unknown frame network '" + name + "' (expected affnet or orinet)");
}

class PyFrameNetwork {
 public:
  PyFrameNetwork(const std::string& kind, const std::optional<std::string>& weights, const std::string& device,
                 const std::string& precision) {
    NetworkOptions o;
    o.device = ParseDevice(device);
    o.precision = ParsePrecision(precision);
    const FrameNetworkKind k = KindFrom(kind);
    const std::string path = weights.value_or(DefaultFrameWeightsPath(kind + ".pth"));
    py::gil_scoped_release release;
    net_ = std::make_unique<FrameNetwork>(WithFileErrors([&] { return LoadFrameNetwork(k, path, o); }));
  }

  py::array Run(const py::object& patches) const {
    if (!py::isinstance<py::array>(patches)) throw py::value_error("patches must be an N x 32 x 32 NumPy array");
    auto a = py::reinterpret_borrow<py::array>(patches);
    if (a.ndim() != 3 || a.shape(1) != 32 || a.shape(2) != 32)
      throw py::value_error("patches must be N x 32 x 32, not of shape " +
                            std::string(py::str(py::tuple(a.attr("shape")))));
    auto floats = CheckedArray<float, py::array::c_style | py::array::forcecast>(a, "patches");
    const size_t count = static_cast<size_t>(a.shape(0));
    py::array_t<float> out({static_cast<py::ssize_t>(count), static_cast<py::ssize_t>(net_->outputs())});
    const float* in = floats.data();
    float* o = out.mutable_data();
    {
      py::gil_scoped_release release;
      if (count > 0) net_->Run(in, count, o);
    }
    return out;
  }

  // N x 2 x 2: the frames the outputs give (AffNetShape, or OriNetRotation of OriNetAngle).
  py::array Frames(const py::object& outputs) const {
    auto a = CheckedArray<float, py::array::c_style | py::array::forcecast>(py::reinterpret_borrow<py::array>(outputs),
                                                                           "outputs");
    if (a.ndim() != 2 || a.shape(1) != net_->outputs())
      throw py::value_error("outputs must be N x " + std::to_string(net_->outputs()));
    const size_t n = static_cast<size_t>(a.shape(0));
    py::array_t<float> out({static_cast<py::ssize_t>(n), py::ssize_t{2}, py::ssize_t{2}});
    float* p = out.mutable_data();
    for (size_t i = 0; i < n; ++i) {
      const float* x = a.data() + i * net_->outputs();
      const PatchFrame f = net_->kind() == FrameNetworkKind::kAffNet ? AffNetShape(x) : OriNetRotation(OriNetAngle(x));
      *p++ = f.a, *p++ = f.b, *p++ = f.c, *p++ = f.d;
    }
    return out;
  }

  const FrameNetwork& impl() const { return *net_; }

 private:
  std::unique_ptr<FrameNetwork> net_;
};

}  // namespace

void RegisterFrames(py::module_& m) {
  py::class_<PyFrameNetwork>(m, "FrameNetwork", R"doc(
A frame network of the extractor's frame stage (Extractor(frames=...)), on
patches cut elsewhere.

FrameNetwork(kind, weights=None, device="cpu", precision="fp32")
  kind       "affnet" (affine shape, 3 outputs) or "orinet" (orientation, 2 outputs)
  weights    the published checkpoint (None: affnet.pth / orinet.pth in
             $GEODESC_FRAME_WEIGHTS or ../shared/models)
Raises OSError for a missing or damaged weights file.
)doc")
      .def(py::init<const std::string&, const std::optional<std::string>&, const std::string&, const std::string&>(),
           py::arg("kind"), py::arg("weights") = py::none(), py::arg("device") = "cpu", py::arg("precision") = "fp32")
      .def("run", &PyFrameNetwork::Run, py::arg("patches"), R"doc(
The network's outputs for N x 32 x 32 patches of raw intensities (0..255; each
is standardised inside, as the authors' input_norm): N x 3 (AffNet) or N x 2
(OriNet) float32, after tanh and the mean over the last layer's outputs.
)doc")
      .def("frames", &PyFrameNetwork::Frames, py::arg("outputs"), R"doc(
The 2 x 2 frames that run()'s outputs give, N x 2 x 2: AffNet's up-is-up shape of
determinant 1, or OriNet's rotation [[cos, sin], [-sin, cos]]; each multiplies
the patch's frame on the right.
)doc")
      .def_property_readonly("backend", [](const PyFrameNetwork& n) { return n.impl().backend_name(); });
  m.attr("FRAME_REGION") = kFrameRegion;
}

}  // namespace geodesc::python
