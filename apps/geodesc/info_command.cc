#include <iostream>

#include "commands.h"
#include "network/descriptor_network.h"

namespace geodesc::cli {

void RegisterInfo(CLI::App& app) {
  auto model = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("info", "Print a model file's metadata (default: the shipped model)");
  cmd->add_option("MODEL", *model, "model file (.gdm)");
  cmd->callback([model] {
    std::string path = model->empty() ? DefaultModelPath() : *model;
    ModelFile m = LoadModel(path);
    size_t weights = 0;
    for (const auto& [name, t] : m.tensors)
      if (name.find("weight") != std::string::npos) weights += t.values.size();
    std::cout << "model:          " << path << "\n"
              << "id:             " << m.id << "\n"
              << "architecture:   " << m.architecture << " (" << weights << " weights)\n"
              << "patch:          " << m.patch_size << "x" << m.patch_size << ", window k = " << m.window_k
              << " sigma\n"
              << "standardization: " << m.standardization << "\n"
              << "descriptor:     " << m.descriptor_dim << "-d float, unit norm\n"
              << "card:\n" << m.card.dump(2) << std::endl;
  });
}

}  // namespace geodesc::cli
