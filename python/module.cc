// The `geodesc` Python module: registration of its parts and the mapping of
// the library's one-line errors onto Python's exceptions.
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "util/error.h"

PYBIND11_MODULE(_geodesc, m) {
  namespace gp = geodesc::python;
  m.doc() = R"doc(
GeoDesc learned local descriptors (Luo et al., ECCV 2018) from Python: the
geodesc C++ library under a thin layer (the same code and results as the
`geodesc` CLI).

    import cv2, geodesc
    extractor = geodesc.Extractor()                # the shipped model
    fa = extractor.extract(cv2.imread("a.png"))    # Features: keypoints N x 4, scores N, descriptors N x 128
    fb = extractor.extract(cv2.imread("b.png"))
    matches, distances = geodesc.match(fa.descriptors, fb.descriptors)   # K x 2 int64, K float32

Errors: ValueError for bad input (dtype, shape, options), OSError for files,
each with the library's one-line message.
)doc";
  m.attr("__version__") = GEODESC_VERSION;
  // Tried before pybind11's default translation (which would make every
  // geodesc::Error a RuntimeError): FileError -> OSError, the rest -> ValueError.
  pybind11::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const gp::FileError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const geodesc::Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  gp::RegisterFeatures(m);
  gp::RegisterModel(m);
  gp::RegisterExtractor(m);
  gp::RegisterFrames(m);
  gp::RegisterMatching(m);
  gp::RegisterOutputs(m);
  gp::RegisterSharding(m);
}
