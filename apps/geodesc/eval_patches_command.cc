// geodesc eval patches: the trainer's held-out validation figures for any
// model or the SIFT baselines, on prepared scenes (never eval/: the scenes a
// run validates on are held out from its training).
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "describe/patch_describer.h"
#include "eval_commands.h"
#include "extraction_flags.h"
#include "evaluation/compactness.h"
#include "network/model_file.h"
#include "training/validation.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/line_plot.h"

namespace geodesc::cli {
namespace {

// Share of `d` in each of `bins` equal bins over [0, 2] (unit descriptors).
PlotSeries Histogram(const std::string& name, const std::vector<float>& d, int bins) {
  PlotSeries s{name, {}, {}};
  std::vector<double> count(static_cast<size_t>(bins), 0);
  for (float v : d) count[static_cast<size_t>(std::clamp(static_cast<int>(v / 2.0f * bins), 0, bins - 1))] += 1;
  for (int b = 0; b < bins; ++b) {
    s.x.push_back((b + 0.5) * 2.0 / bins);
    s.y.push_back(d.empty() ? 0 : count[static_cast<size_t>(b)] / static_cast<double>(d.size()));
  }
  return s;
}

}  // namespace

void RegisterEvalPatches(CLI::App* eval) {
  struct Args {
    std::vector<std::string> data;
    std::string descriptor = "geodesc", model, json, plot;
    int set_size = 64, match_sets = 32;
    uint64_t seed = 1;
    int batch_size = 512;
    bool quantize = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = eval->add_subcommand(
      "patches", "Held-out validation figures (FPR95, match-set top-1, AP) of a model or SIFT on prepared scenes");
  cmd->add_option("--data", a->data, "prepared scene directories (the runs' validation scenes)")->required();
  cmd->add_option("--descriptor", a->descriptor, "geodesc | sift | rootsift | dspsift | tfeat")
      ->check(CLI::IsMember({"geodesc", "sift", "rootsift", "dspsift", "tfeat"}))->capture_default_str();
  cmd->add_option("--model", a->model, kModelHelp);
  cmd->add_option("--set-size", a->set_size, "match-set size (the trainer uses its config's, at most 64)")
      ->check(CLI::Range(2, 64))->capture_default_str();
  cmd->add_option("--match-sets", a->match_sets, "match sets drawn (32 = the trainer's; more = tighter figures)")
      ->check(CLI::Range(1, 100000))->capture_default_str();
  cmd->add_option("--seed", a->seed, "the run's config seed (same seed = the trainer's pairs)")->capture_default_str();
  cmd->add_option("--batch-size", a->batch_size, "network batch size")->check(CLI::Range(1, 65536))->capture_default_str();
  cmd->add_flag("--quantize", a->quantize, "uint8 descriptors (measured de-quantised, as the matcher uses them)");
  cmd->add_option("--json", a->json, "write all figures as JSON");
  cmd->add_option("--plot", a->plot, "write the distance histograms as PNG");
  cmd->callback([a] {
    std::vector<SceneDataset> scenes;
    for (const std::string& dir : a->data) scenes.push_back(ReadSceneDataset(dir, true));
    for (const SceneDataset& s : scenes)
      Check(std::abs(s.window_k - scenes[0].window_k) < 1e-6 && std::abs(s.level_blur - scenes[0].level_blur) < 1e-9,
            s.name + ": prepared with another window k or level blur");
    NetworkOptions net;
    net.batch_size = a->batch_size;
    PatchDescriber describer(ParseDescriptorKind(a->descriptor), a->model, net, a->quantize);
    describer.SetSiftPatchSpan(scenes[0].window_k);
    if (const DescriptorNetwork* n = describer.network())
      Check(std::abs(n->model().window_k - scenes[0].window_k) < 1e-3,
            "the model was trained on patches of window k = " + std::to_string(n->model().window_k) +
                ", the scenes hold k = " + std::to_string(scenes[0].window_k));
    if (const DescriptorNetwork* n = describer.network())
      Check(std::abs(n->model().level_blur - scenes[0].level_blur) < 1e-9,
            "the model was trained on patches at level blur " + std::to_string(n->model().level_blur) +
                ", the scenes hold " + std::to_string(scenes[0].level_blur));
    const ValidationSet set = MakeValidationSet(&scenes, a->set_size, a->seed, a->match_sets);
    std::vector<cv::Mat> described;  // every descriptor, for the PCA
    auto describe = [&](const std::vector<PatchRef>& refs) {
      const int side = scenes[0].patches->patch_size();
      cv::Mat column(static_cast<int>(refs.size()) * side, side, CV_8U);
      for (size_t i = 0; i < refs.size(); ++i)
        std::copy_n(scenes[refs[i].scene].patches->patch(refs[i].patch), side * side,
                    column.ptr<uint8_t>(static_cast<int>(i) * side));
      // uint8 descriptors are measured as the matcher sees them: de-quantised, unit norm.
      cv::Mat d = FloatDescriptors(describer.Describe(column));
      described.push_back(d);
      return d;
    };
    ValidationDistances d;
    const ValidationMetrics m = Validate(set, describe, &d);
    std::string name = a->descriptor + (a->quantize ? " uint8" : "");
    nlohmann::json j = {{"benchmark", "patches"}, {"descriptor", a->descriptor}, {"quantized", a->quantize},
                        {"seed", a->seed}, {"match_sets", a->match_sets}};
    if (const DescriptorNetwork* n = describer.network()) {
      TagModel(n->model(), &j);
      j["model_steps"] = n->model().steps();
      name += " " + n->model().id.substr(0, 8);
    }
    for (const SceneDataset& s : scenes) j["scenes"].push_back(s.name);
    j["metrics"] = m.ToJson();
    // Compact-Dim (paper §5.2) of the validation patches' descriptors: a quick
    // relative reading (tens of thousands of descriptors, many patches twice).
    cv::Mat all;
    cv::vconcat(described, all);
    const int compact_dim = CompactDim(ExplainedVariance(all), 0.9);
    j["compact_dim"] = compact_dim;
    j["compact_dim_descriptors"] = all.rows;
    std::printf("%s on %zu scenes:\n  random negatives: FPR95 %.4f (%d positives, %d negatives), with S_patch >= 0.5 "
                "%.4f (%d), AP %.4f, positives beyond the median negative %.4f\n"
                "  within match sets: FPR95 %.4f (%d negatives), top-1 %.4f (%d sets of %d)\n"
                "  Compact-Dim (t = 0.9) of the %d descriptors: %d\n",
                name.c_str(), scenes.size(), m.fpr95, m.positives, m.negatives, m.fpr95_similar, m.similar_positives,
                m.average_precision, m.far_positives, m.fpr95_matchset, m.matchset_negatives, m.matchset_accuracy,
                set.sets.num_sets, set.sets.set_size, all.rows, compact_dim);
    if (!a->plot.empty()) {
      PlotOptions po;
      po.title = "Descriptor distances on held-out pairs (" + name + ")";
      po.x_label = "L2 distance";
      po.y_label = "share of pairs";
      std::vector<uchar> png;
      cv::imencode(".png",
                   DrawLinePlot({Histogram("positives (random track pairs)", d.positives, 40),
                                 Histogram("positives with S_patch >= 0.5", d.similar_positives, 40),
                                 Histogram("negatives (random)", d.negatives, 40),
                                 Histogram("negatives within match sets", d.matchset_negatives, 40)}, po),
                   png);
      WriteFileAtomic(a->plot, png.data(), png.size());
    }
    if (!a->json.empty()) WriteFileAtomic(a->json, j.dump(1) + "\n");
  });
}

}  // namespace geodesc::cli
