// geodesc: learned local descriptors (GeoDesc, ECCV 2018) for image matching
// and COLMAP reconstruction. A thin layer over the library: errors surface as
// one line "geodesc: <message>" and exit code 1.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <iostream>
#include <opencv2/core/utility.hpp>

#include "commands.h"
#include "util/error.h"

int main(int argc, char** argv) {
  // A file-size limit (ulimit -f) would otherwise kill us mid-write with
  // SIGXFSZ; ignored, the write fails with EFBIG and we report it like a full
  // disk, removing the temporary file.
  std::signal(SIGXFSZ, SIG_IGN);
  cv::setNumThreads(0);  // our own loops use OpenMP; keep OpenCV from oversubscribing
  CLI::App app{"geodesc: GeoDesc local descriptors, matching and COLMAP export"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(GEODESC_VERSION));
  geodesc::cli::RegisterExtract(app);
  geodesc::cli::RegisterMatch(app);
  geodesc::cli::RegisterColmapExport(app);
  geodesc::cli::RegisterReconstruct(app);
  geodesc::cli::RegisterMatchPairs(app);
  geodesc::cli::RegisterColmapMerge(app);
  geodesc::cli::RegisterPairs(app);
  geodesc::cli::RegisterTrainCodebook(app);
  geodesc::cli::RegisterInfo(app);
  geodesc::cli::RegisterBench(app);
  geodesc::cli::RegisterTrain(app);
  geodesc::cli::RegisterTrainPca(app);
  geodesc::cli::RegisterTrainFrames(app);
  geodesc::cli::RegisterPrepare(app);
  geodesc::cli::RegisterPrepareWarps(app);
  geodesc::cli::RegisterEval(app);
  geodesc::cli::RegisterModelView(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are ParseErrors that succeed: CLI11 prints them.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    // A bad flag is bad input like any other: one line, exit 1 (CLI11's own
    // message spans two lines and exits 104-109).
    std::string message = e.what();
    std::replace(message.begin(), message.end(), '\n', ' ');
    std::cerr << "geodesc: " << message << std::endl;
    return 1;
  } catch (const geodesc::Error& e) {
    std::cerr << "geodesc: " << e.what() << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "geodesc: internal error: " << e.what() << std::endl;
    return 2;
  }
  return 0;
}
