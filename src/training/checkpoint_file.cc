#include "training/checkpoint_file.h"

#include "util/atomic_file.h"

namespace geodesc {

void WriteCheckpointFile(const std::string& path, const torch::nn::Module& net, const torch::optim::Optimizer& optimizer,
                         const CheckpointFields& fields) {
  torch::serialize::OutputArchive archive, model_archive, optim_archive;
  net.save(model_archive);
  optimizer.save(optim_archive);
  archive.write("model", model_archive);
  archive.write("optimizer", optim_archive);
  for (const auto& [name, value] : fields) archive.write(name, value);
  const std::string temp = TempPathFor(path);
  archive.save_to(temp);
  CommitTempFile(temp, path);
}

}  // namespace geodesc
