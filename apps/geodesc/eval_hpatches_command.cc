// geodesc eval hpatches: the HPatches benchmark (verification, matching,
// retrieval) on a patch set in the release format; geodesc eval hpatches-make:
// such a set built from image sequences with ground-truth homographies.
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "describe/patch_describer.h"
#include "eval_commands.h"
#include "extraction_flags.h"
#include "evaluation/hpatches_csv.h"
#include "evaluation/hpatches_maker.h"
#include "evaluation/hpatches_tasks.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "matching/match_visualization.h"
#include "util/line_plot.h"
#include "util/progress.h"

namespace geodesc::cli {
namespace fs = std::filesystem;

namespace {

void PrintTable(const nlohmann::json& r) {
  auto pct = [](const nlohmann::json& v) {
    char buf[16];
    if (v.is_null()) return std::string("     -");
    std::snprintf(buf, sizeof(buf), "%6.1f", 100 * v.get<double>());
    return std::string(buf);
  };
  const nlohmann::json& v = r["verification"];
  const nlohmann::json& m = r["matching"];
  const nlohmann::json& t = r["retrieval"];
  std::printf("%-22s %6s %6s %6s %6s\n", "task (mAP %)", "easy", "hard", "tough", "mean");
  for (const char* kind : {"inter", "intra"})
    std::printf("%-22s %s %s %s\n", (std::string("verification ") + kind).c_str(), pct(v["e"][kind]["ap"]).c_str(),
                pct(v["h"][kind]["ap"]).c_str(), pct(v["t"][kind]["ap"]).c_str());
  for (const char* g : {"view", "illum"})
    std::printf("%-22s %s %s %s %s\n", (std::string("matching ") + g).c_str(), pct(m["e"][g]).c_str(),
                pct(m["h"][g]).c_str(), pct(m["t"][g]).c_str(), pct(m[std::string("mean_") + g]).c_str());
  std::printf("%-22s %s %s %s %s\n", "retrieval", pct(t["e"]["mean"]).c_str(), pct(t["h"]["mean"]).c_str(),
              pct(t["t"]["mean"]).c_str(), pct(t["mean"]).c_str());
  std::printf("mAP  verification %s   matching %s   retrieval %s\n", pct(r["mean"]["verification"]).c_str(),
              pct(r["mean"]["matching"]).c_str(), pct(r["mean"]["retrieval"]).c_str());
}

cv::Mat Plot(const nlohmann::json& r, const std::string& name) {
  const char* levels[] = {"e", "h", "t"};
  std::vector<PlotSeries> per_level;
  auto add = [&](const std::string& label, auto get) {
    PlotSeries s{label, {}, {}};
    for (int l = 0; l < 3; ++l) {
      nlohmann::json v = get(levels[l]);
      if (v.is_null()) continue;
      s.x.push_back(l + 1);
      s.y.push_back(100 * v.get<double>());
    }
    if (!s.x.empty()) per_level.push_back(s);
  };
  add("verification inter", [&](const char* l) { return r["verification"][l]["inter"]["ap"]; });
  add("verification intra", [&](const char* l) { return r["verification"][l]["intra"]["ap"]; });
  add("matching view", [&](const char* l) { return r["matching"][l]["view"]; });
  add("matching illum", [&](const char* l) { return r["matching"][l]["illum"]; });
  add("retrieval", [&](const char* l) { return r["retrieval"][l]["mean"]; });
  PlotOptions o;
  o.title = "HPatches " + name + ": mAP % per level (1 easy, 2 hard, 3 tough)";
  o.x_label = "level";
  o.y_label = "mAP %";
  std::vector<PlotSeries> pools;
  for (const char* l : levels) {
    PlotSeries s{std::string("retrieval ") + l, {}, {}};
    for (size_t k : r["retrieval"]["pool_sizes"].get<std::vector<size_t>>()) {
      s.x.push_back(std::log10(static_cast<double>(k)));
      s.y.push_back(100 * r["retrieval"][l][std::to_string(k)].get<double>());
    }
    pools.push_back(s);
  }
  PlotOptions p;
  p.title = "HPatches " + name + ": retrieval mAP % against pool size";
  p.x_label = "log10 pool size";
  p.y_label = "mAP %";
  return StackPlots({DrawLinePlot(per_level, o), DrawLinePlot(pools, p)});
}

}  // namespace

void RegisterEvalHPatches(CLI::App* eval) {
  struct Args {
    std::string data, split = "full", descriptor = "geodesc", model, device = "auto", name, json, plots,
                      descriptors_out, descriptors_in;
    bool quantize = false, raw = false;
    int batch_size = 512, dims = 0;
    std::string pca;
    // The model's training blur: on by default for GeoDesc patches described
    // here (patches cut elsewhere are sharper than those it learned from).
    bool input_blur = false, no_input_blur = false;
    double input_blur_px = 0;
    HPatchesTaskOptions tasks;
  };
  auto a = std::make_shared<Args>();
  CLI::App* h = eval->add_subcommand("hpatches", "HPatches verification / matching / retrieval mAP (paper §4.1)");
  h->add_option("--data", a->data, "HPatches root: <seq>/{ref,e1..e5,h1..h5,t1..t5}.png")->required();
  h->add_option("--split", a->split, "full | a | b | c | illum | view")
      ->check(CLI::IsMember({"full", "a", "b", "c", "illum", "view"}))->capture_default_str();
  h->add_option("--descriptor", a->descriptor, "geodesc | sift | rootsift | dspsift | tfeat")
      ->check(CLI::IsMember({"geodesc", "sift", "rootsift", "dspsift", "tfeat"}))->capture_default_str();
  h->add_option("--model", a->model, kModelHelp);
  h->add_flag("--quantize", a->quantize, "uint8 descriptors (distances on the quantised values)");
  h->add_option("--dims", a->dims, "GeoDesc: PCA-compacted descriptors of this dimension (0: all 128)")
      ->check(CLI::Range(0, 128))->capture_default_str();
  h->add_option("--pca", a->pca, "the PCA file for --dims (default: the model's MODEL.pca)");
  h->add_flag("--raw", a->raw, "TFeat only: its outputs as they are, not unit-normalised (as its authors match them)");
  h->add_flag(
      "--input-blur", a->input_blur,
      "GeoDesc: blur each resized patch to the model's training-patch blur (32 level_blur / k px, from the model "
      "file), as the model sees patches it cuts itself (the default for GeoDesc described here; name -blurred)");
  h->add_flag("--no-input-blur", a->no_input_blur,
              "GeoDesc: feed the patches as they are cut, sharper than the model's training patches");
  h->add_option("--input-blur-px", a->input_blur_px,
                "any descriptor: blur each patch by this sigma in pixels of a 32x32 patch instead (a control for "
                "--input-blur)")
      ->check(CLI::Range(0.0, 16.0));
  h->add_option("--batch-size", a->batch_size, "network batch size")->check(CLI::Range(1, 65536))->capture_default_str();
  h->add_option("--device", a->device, "auto | cpu | cuda")->check(CLI::IsMember({"auto", "cpu", "cuda"}));
  h->add_option("--name", a->name, "descriptor name in the CSV layout (default: the descriptor, -u8 if quantised, -blurred at the model's blur)");
  h->add_option("--json", a->json, "write all figures as JSON");
  h->add_option("--plots", a->plots, "write hpatches-<name>.png into this folder");
  h->add_option("--descriptors-out", a->descriptors_out, "also write <dir>/<name>/<seq>/<type>.csv");
  h->add_option("--descriptors-in", a->descriptors_in, "evaluate <dir>/<name>/<seq>/<type>.csv instead of describing");
  h->add_option("--verification-pairs", a->tasks.verification_pairs, "positives = each kind of negatives")
      ->capture_default_str();
  h->add_option("--queries", a->tasks.retrieval_queries, "retrieval queries")->capture_default_str();
  h->add_option("--distractors", a->tasks.retrieval_distractors, "retrieval distractors")->capture_default_str();
  h->add_option("--seed", a->tasks.seed, "seed of the pair / query sampling")->capture_default_str();
  h->callback([a] {
    Check(a->descriptors_in.empty() || a->descriptors_out.empty(), "--descriptors-in and --descriptors-out exclude each other");
    a->tasks.Check();
    Check(!a->raw || a->descriptor == "tfeat", "--raw applies to --descriptor tfeat only");
    Check(!(a->raw && a->quantize), "--raw and --quantize exclude each other (quantising needs unit rows)");
    Check(!a->input_blur || (a->descriptor == "geodesc" && a->descriptors_in.empty()),
          "--input-blur applies to --descriptor geodesc, described here");
    Check(!(a->input_blur && a->input_blur_px > 0), "--input-blur and --input-blur-px exclude each other");
    Check(!(a->no_input_blur && (a->input_blur || a->input_blur_px > 0)),
          "--no-input-blur excludes --input-blur and --input-blur-px");
    Check(a->input_blur_px == 0 || a->descriptors_in.empty(), "--input-blur-px needs patches described here");
    if (!a->no_input_blur && a->input_blur_px == 0 && a->descriptor == "geodesc" && a->descriptors_in.empty())
      a->input_blur = true;
    std::ostringstream blur_px;
    blur_px << a->input_blur_px;
    const std::string name = !a->name.empty() ? a->name : a->descriptor + (a->dims > 0 ? "-" + std::to_string(a->dims) : "") + (a->quantize ? "-u8" : "") + (a->raw ? "-raw" : "") + (a->input_blur ? "-blurred" : "") + (a->input_blur_px > 0 ? "-blur" + blur_px.str() : "");
    std::vector<std::string> seqs = HPatchesSplit(a->split, ListHPatchesSequences(a->data));
    std::unique_ptr<PatchDescriber> describer;
    if (a->descriptors_in.empty()) {
      NetworkOptions net;
      net.batch_size = a->batch_size;
      net.device = ParseDevice(a->device);
      describer =
          std::make_unique<PatchDescriber>(ParseDescriptorKind(a->descriptor), a->model, net, a->quantize, !a->raw);
      describer->UsePca(a->dims, a->pca);
      if (a->input_blur) describer->SetInputBlur(ModelInputBlur(describer->network()->model()));
      if (a->input_blur_px > 0) describer->SetInputBlur(a->input_blur_px);
    }
    std::vector<HPatchesDescribed> described;
    {
      ProgressBar bar(a->descriptors_in.empty() ? "describe" : "read csv");
      for (size_t i = 0; i < seqs.size(); ++i) {
        HPatchesSequence seq = ReadHPatchesSequence((fs::path(a->data) / seqs[i]).string());
        HPatchesDescribed d;
        d.name = seq.name;
        d.ref_patch_std = RefPatchStd(seq);
        if (!a->descriptors_in.empty()) {
          d.descriptors = ReadSequenceDescriptors((fs::path(a->descriptors_in) / name / seq.name).string(), seq.size());
        } else {
          for (const cv::Mat& column : seq.images) d.descriptors.push_back(describer->Describe(column));
          if (!a->descriptors_out.empty())
            WriteSequenceDescriptors((fs::path(a->descriptors_out) / name / seq.name).string(), d.descriptors);
        }
        for (cv::Mat& m : d.descriptors)
          if (m.type() != CV_32F) m.convertTo(m, CV_32F);
        described.push_back(std::move(d));
        bar.Update(i + 1, seqs.size());
      }
      bar.Finish();
    }
    ProgressBar bar("tasks");
    nlohmann::json r = EvaluateHPatches(described, a->tasks, bar.callback());
    bar.Finish();
    r["benchmark"] = "hpatches";
    r["descriptor"] = a->descriptor;
    r["name"] = name;
    r["split"] = a->split;
    r["data"] = a->data;
    // Upright (our maker's default) or in the regions' dominant orientation (the release): null if unknown.
    std::optional<bool> oriented = HPatchesSetOriented(a->data);
    r["oriented"] = oriented ? nlohmann::json(*oriented) : nlohmann::json();
    r["quantized"] = a->quantize;
    if (a->dims > 0) r["dims"] = a->dims;
    r["normalized"] = !a->raw;
    r["input_blur"] = a->input_blur ? ModelInputBlur(describer->network()->model()) : a->input_blur_px;
    r["descriptors_from"] = a->descriptors_in.empty() ? "computed" : a->descriptors_in;
    r["model"] = "";
    if (describer && describer->network()) TagModel(describer->network()->model(), &r);
    std::printf("HPatches, split %s: %zu sequences, %zu patches per image; descriptor %s\n", a->split.c_str(),
                seqs.size(), r["patches_per_image"].get<size_t>(), name.c_str());
    PrintTable(r);
    if (!a->json.empty()) WriteFileAtomic(a->json, r.dump(1) + "\n");
    if (!a->plots.empty()) {
      fs::create_directories(a->plots);
      WriteImageAtomic((fs::path(a->plots) / ("hpatches-" + name + ".png")).string(), Plot(r, name));
    }
  });
}

void RegisterEvalHPatchesMake(CLI::App* eval) {
  struct Args {
    std::string sequences, out;
    HPatchesMakerOptions options;
  };
  auto a = std::make_shared<Args>();
  CLI::App* h = eval->add_subcommand("hpatches-make", "build an HPatches-format patch set from image sequences + homographies");
  h->add_option("--sequences", a->sequences, "folder of sequences: <seq>/img1..img6 + H1to2p..H1to6p")->required();
  h->add_option("--out", a->out, "output HPatches root")->required();
  h->add_option("--max-patches", a->options.max_patches, "patches per sequence")->capture_default_str();
  h->add_option("--seed", a->options.seed, "jitter seed")->capture_default_str();
  h->add_flag("--oriented", a->options.oriented,
              "turn each region to its dominant gradient orientation, as the HPatches release does (default: upright)");
  h->add_option("--region-factor", a->options.region_factor, "region half-width / detected sigma")
      ->check(CLI::PositiveNumber)->capture_default_str();
  h->callback([a] {
    ProgressBar bar("hpatches-make");
    std::vector<HPatchesMakerStats> stats = MakeHPatchesFromSequences(a->sequences, a->out, a->options, bar.callback());
    bar.Finish();
    std::printf("%-12s %-8s %7s %5s %5s %5s   overlap e/h/t\n", "sequence", "source", "patches", "dog", "hess", "harr");
    for (const HPatchesMakerStats& s : stats)
      std::printf("%-12s %-8s %7zu %5zu %5zu %5zu   %.2f %.2f %.2f\n", s.name.c_str(), s.source.c_str(), s.patches,
                  s.kept[0], s.kept[1], s.kept[2], s.median_overlap[0], s.median_overlap[1], s.median_overlap[2]);
    std::printf("wrote %s (and hpatches-make.json)\n", a->out.c_str());
  });
}

}  // namespace geodesc::cli
