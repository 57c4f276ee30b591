#include "commands.h"
#include "util/error.h"

namespace geodesc::cli {

void RegisterColmapExport(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("colmap-export", "Write features and matches into a COLMAP database");
  cmd->callback([] { throw Error("colmap-export: not built yet"); });
}

}  // namespace geodesc::cli
