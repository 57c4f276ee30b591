// geodesc model-view: a picture of any COLMAP sparse model (ours or COLMAP's),
// the one `eval sfm --plot` draws, for models reconstructed earlier.
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "colmap/model_view.h"
#include "colmap/sparse_model.h"
#include "commands.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace geodesc::cli {

void RegisterModelView(CLI::App& app) {
  struct Args {
    std::string model, out, title;
    int size = 900;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("model-view", "Draw a COLMAP sparse model (points and cameras) as PNG");
  cmd->add_option("MODEL", a->model, "sparse model folder (cameras, images, points3D as .bin or .txt)")->required();
  cmd->add_option("--out", a->out, "PNG to write")->required();
  cmd->add_option("--title", a->title, "caption (default: the model folder)");
  cmd->add_option("--size", a->size, "picture side, pixels")->check(CLI::Range(200, 8000))->capture_default_str();
  cmd->callback([a] {
    const colmap::SparseModel model = colmap::ReadSparseModel(a->model);
    Check(!model.points3D.empty(), a->model + ": the model has no 3D points to draw");
    std::vector<uchar> png;
    Check(cv::imencode(".png", colmap::DrawModelView(model, a->size, a->title.empty() ? a->model : a->title), png),
          "could not encode the picture");
    WriteFileAtomic(a->out, png.data(), png.size());
    std::cout << "wrote " << a->out << std::endl;
  });
}

}  // namespace geodesc::cli
