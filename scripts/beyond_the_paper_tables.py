#!/usr/bin/env python3
"""docs/BEYOND_THE_PAPER.md from the result files of the capabilities beyond the paper (docs/results/beyond-the-paper/*.json and
the benchmark files of docs/results/): the model's own ratio, DSP-SIFT, compact descriptors and
affine view synthesis. Every figure is read from a JSON file that a command wrote; the commands
are in docs/BEYOND_THE_PAPER.md itself.   usage: scripts/beyond_the_paper_tables.py > docs/BEYOND_THE_PAPER.md"""
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
R = os.path.join(HERE, "..", "docs", "results")
I = os.path.join(R, "beyond-the-paper")


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        return None


def row(cells):
    return "| " + " | ".join(str(c) for c in cells) + " |"


def table(header, rows):
    out = [row(header), row(["---"] * len(header))]
    out += [row(r) for r in rows]
    return "\n".join(out)


def n(v):
    return f"{v:,}"


def part3():
    out = ["## 3. The model carries its calibrated ratio", ""]
    cal = load(os.path.join(I, "ratio-calibration.json"))
    ev = load(os.path.join(R, "ratio-geodesc.json"))
    if not cal:
        return out + ["(not measured)", ""]
    if cal.get("sfm_scenes"):
        out += [
            "`geodesc eval ratio --data '' --sfm work/scenes/SCENE ... --store-in M.gdm` (what "
            "`scripts/ship_model.sh` ran for the model it shipped, on that model's own validation scenes, held out "
            f"from its training): {cal['sfm_pairs']} image pairs of each scene's SfM model, spread from near to "
            "wide, nearest-neighbour matches correct within "
            f"{cal['epipolar_px']:g} px of the epipolar lines of the reconstructed cameras (distortion undone; "
            "`evaluation/sfm_pair_ground_truth.h`). The ratio is where the model's precision equals SIFT's at Lowe's "
            "0.8. The evaluation sets are shown for comparison only (never used: `--store-in` refuses them).",
            "",
        ]
    else:
        out += [
            "`geodesc eval ratio --data '' --synthetic ../shared/data/train/SCENE/images ... --store-in M.gdm` "
            "(what `scripts/ship_model.sh` ran for the model it shipped, on the photos of that model's own "
            "validation scenes, held out from its training): each of "
            f"the {cal['synthetic_images']} images against {cal['synthetic_warps']} random warps of itself "
            "(rotation up to 30 degrees, scale 2^±0.5, corners moved by up to 8 % of the shorter side, gain ±20 %, "
            "offset ±15, noise σ 2; `evaluation/synthetic_pairs.h`), nearest-neighbour matches correct within 3 px "
            "of the warp. The ratio is where the model's precision equals SIFT's at Lowe's 0.8. The evaluation sets "
            "give almost the same value, shown for comparison only (never used: `--store-in` refuses them).",
            "",
        ]
    def real_pairs(j):
        return f"real pairs ({j['sfm_pairs']} per scene, correct within {j['epipolar_px']:g} px of the SfM " \
               f"cameras' epipolar lines; `eval ratio --sfm`)"
    # What the stored ratio was calibrated on: real pairs of the held-out scenes (`--sfm`, from
    # the ship after 7dbf9215) or random warps of their photos (`--synthetic`).
    kind = real_pairs(cal) if cal.get("sfm_scenes") else "synthetic warps"
    rows = [[f"held-out training scenes, {kind} (stored)", n(cal["descriptors"]["sift"]["samples"]),
             f"{cal['baseline_precision']:.3f}", f"**{cal['matching_ratio']:.3f}**"]]
    # The other kind of held-out data, measured for comparison only.
    sfm = load(os.path.join(I, "ratio-calibration-sfm.json"))
    if sfm and not cal.get("sfm_scenes"):
        rows.append([f"held-out training scenes, {real_pairs(sfm)}; model {sfm['model'][:8]}, comparison only",
                     n(sfm["descriptors"]["sift"]["samples"]), f"{sfm['baseline_precision']:.3f}",
                     f"{sfm['matching_ratio']:.3f}"])
    if ev:
        rows.append(["Oxford + Strecha (eval/, `eval ratio` default; comparison only)",
                     n(ev["descriptors"]["sift"]["samples"]), f"{ev['baseline_precision']:.3f}",
                     f"{ev['matching_ratio']:.3f}"])
    out += [f"Model {cal['model'][:8]} ({cal.get('model_name', '')}):", "",
            table(["data", "samples (SIFT)", "SIFT precision at 0.8", "GeoDesc ratio at that precision"], rows), ""]
    if sfm and not cal.get("sfm_scenes"):
        def at(descriptor, ratio=0.8):
            return next(p for p in sfm["descriptors"][descriptor]["curve"] if abs(p["ratio"] - ratio) < 1e-6)
        g, t = at("geodesc"), at("sift")
        out += [f"On real pairs the target is far lower than on warps (SIFT's precision at 0.8: "
                f"{sfm['baseline_precision']:.3f} against {cal['baseline_precision']:.3f}), so the warps' ratio is "
                f"strict for real photos. There GeoDesc's nearest neighbours are the more precise at every ratio: at "
                f"0.8, {g['precision']:.3f} ({n(g['correct'])} correct of {n(g['putative'])}) against SIFT's "
                f"{t['precision']:.3f} ({n(t['correct'])} of {n(t['putative'])}; the epipolar check passes a wrong match "
                "along the line, for both). The next shipped model is "
                "calibrated on these real pairs (`scripts/ship_model.sh` passes `--sfm` for prepared validation "
                "scenes); the shipped one keeps its stored ratio, which its benchmarks were measured with.", ""]
    stored = round(cal["matching_ratio"], 3)
    rows = []
    for k in range(2, 7):
        a = load(os.path.join(I, f"graf1-{k}-geodesc-r089.json"))
        b = load(os.path.join(I, f"graf1-{k}-geodesc-rcal.json"))
        if not a or not b:
            continue
        cells = [f"1 -> {k}"]
        for x in (a, b):
            prec = x["correct"] / x["putative"] if x["putative"] else 0
            cells += [f"{n(x['putative'])} / {n(x['inliers'])} / {n(x['correct'])} ({100 * prec:.1f} %)"]
        rows.append(cells)
    if rows:
        out += [f"Oxford graf through `geodesc match --geometry homography --gt-homography` (homography RANSAC, "
                f"correct within 3 px): the default 0.89 against the model's stored {stored}. "
                "putative / inliers / correct (precision = correct / putative):", "",
                table(["pair", "ratio 0.89", f"ratio {stored}"], rows), ""]
    rows = []
    for label, path in [("none (the paper's protocol, docs/RESULTS.md)", os.path.join(R, "sfm-herzjesu-P8-geodesc.json")),
                        ("0.89", os.path.join(I, "sfm-herzjesu-P8-geodesc-r089.json")),
                        (str(stored), os.path.join(I, "sfm-herzjesu-P8-geodesc-rcal.json"))]:
        s = load(path)
        if not s:
            continue
        acc = s.get("camera_accuracy", {})
        rows.append([label, f"{s['registered_images']}/{s['images']}", n(s["matches"]), n(s["sparse_points"]),
                     n(s["observations"]), f"{s['mean_track_length']:.2f}", f"{s['mean_reprojection_error_px']:.2f}",
                     f"{acc.get('median_position_error', float('nan')):.4f}",
                     f"{acc.get('median_rotation_error_deg', float('nan')):.3f}"])
    if rows:
        out += ["Herzjesu-P8 through `geodesc eval sfm --ratio R` (the shipped model, mutual nearest neighbours "
                "with the ratio test, COLMAP matches_importer + mapper):", "",
                table(["ratio", "registered", "matches", "points", "observations", "track length",
                       "reproj. px", "median position error m", "median rotation error deg"], rows), ""]
    return out


def part4():
    out = ["## 4. DSP-SIFT", "",
           "`--descriptor dspsift` (`describe/dsp_sift.h`): on the same SIFT keypoints, OpenCV's SIFT descriptor at "
           "10 window sizes from 0.25 to 3 times the keypoint's (COLMAP 3.8's `dsp_max_scale`, `dsp_num_scales` "
           "and spacing min + s (max - min) / num, but 0.25 for its `dsp_min_scale` 1/6), on the keypoint's "
           "own scale-space level, averaged, then RootSIFT-normalised. OpenCV 4.6's cv::SIFT::compute overflows "
           "a heap buffer for windows under about 1 px on their level (it sizes the buffer of the 128 output "
           "floats by the window's pixel count; found with valgrind): such windows are widened to 1.25 px on "
           "their level. The figures made before that fix (the first at 1/6 under tcmalloc, then an Oxford run "
           "at 0.25) were discarded; the HPatches-format patches never reach that size. `scripts/run_benchmarks.sh` puts its rows in every table of "
           "[RESULTS.md](RESULTS.md) that has SIFT's (generated by `geodesc eval report`). In brief:", ""]
    rows = []
    for d, name in [("sift", "SIFT"), ("rootsift", "RootSIFT"), ("dspsift", "DSP-SIFT")]:
        hp = load(os.path.join(R, f"hpatches-{d}.json"))
        ho = load(os.path.join(R, f"homography-{d}.json"))
        g = load(os.path.join(R, f"graf1-3-{d}.json"))
        s = load(os.path.join(R, f"sfm-herzjesu-P8-{d}.json"))
        f = load(os.path.join(R, f"sfm-fountain-P11-{d}.json"))
        def hpf(j):
            if not j:
                return ""
            m = j.get("mean", j.get("summary", {}))
            try:
                return f"{100 * m['verification']:.1f} / {100 * m['matching']:.1f} / {100 * m['retrieval']:.1f}"
            except (KeyError, TypeError):
                return "see RESULTS.md"
        rows.append([name, hpf(hp),
                     f"{100 * ho['overall']['matching_score']:.1f} / {100 * ho['overall']['recall']:.1f}" if ho else "",
                     n(g["correct"]) if g else "", n(s["sparse_points"]) if s else "", n(f["sparse_points"]) if f else ""])
    out += [table(["descriptor", "HPatches-format V / M / R", "Oxford MS / recall %", "graf 1-3 correct",
                   "Herzjesu points", "Fountain points"], rows), ""]
    missing = [name for name, f in [("HPatches-format set", "hpatches-dspsift.json"),
                                    ("Oxford pairs", "homography-dspsift.json"), ("graf 1-3", "graf1-3-dspsift.json"),
                                    ("ratio criterion", "ratio-dspsift.json"), ("compactness", "compactness-dspsift.json"),
                                    ("oriented HPatches-format set", "hpatches-oriented-dspsift.json"),
                                    ("Herzjesu SfM", "sfm-herzjesu-P8-dspsift.json"), ("Fountain SfM", "sfm-fountain-P11-dspsift.json")]
               if not os.path.exists(os.path.join(R, f))]
    if missing:
        out += ["Not measured yet for DSP-SIFT (the commands are in `scripts/run_benchmarks.sh`, which fills them in "
                "on its next run): " + ", ".join(missing) + ".", ""]
    return out


def part2():
    out = ["## 2. Compact descriptors: PCA to 64 or 32 dimensions", ""]
    log = os.path.join(I, "train-pca.log")
    if os.path.exists(log):
        last = [l for l in open(log).read().splitlines() if l.startswith("PCA of model")]
        if last:
            out += ["`geodesc train-pca --images ../shared/data/train/*/images --per-folder 2 --per-image 1000 "
                    "--out models/geodesc.pca` (training scenes only; the command refuses folders under "
                    "../shared/data/eval): " + last[-1].replace("PCA of model", "model") + ".", ""]
    out += ["`--dims 64` / `--dims 32` (extract, match, colmap-export, the benchmarks, Python `Extractor(dims=)`) "
            "project onto the first principal directions and renormalise, before any uint8 quantisation. "
            "HPatches-format mAP in % on our Oxford-made set (`eval hpatches --dims K [--quantize]`):", ""]
    rows = []
    for label, path in [("128 float", "hpatches-geodesc.json"), ("128 uint8", "hpatches-geodesc-u8.json"),
                        ("64 float", "hpatches-geodesc-d64.json"), ("64 uint8", "hpatches-geodesc-d64-u8.json"),
                        ("64 float, whitened PCA", "beyond-the-paper/hpatches-geodesc-d64-whiten.json"),
                        ("32 float", "hpatches-geodesc-d32.json"), ("32 uint8", "hpatches-geodesc-d32-u8.json"),
                        ("32 float, whitened PCA", "beyond-the-paper/hpatches-geodesc-d32-whiten.json")]:
        j = load(os.path.join(R, path))
        if j:
            m = j["mean"]
            rows.append([label, f"{100 * m['verification']:.1f}", f"{100 * m['matching']:.1f}", f"{100 * m['retrieval']:.1f}"])
    out += [table(["dims", "verification", "matching", "retrieval"], rows), ""]
    deltas = {}  # dims -> whitened minus plain mAP, points
    for k in (64, 32):
        plain = load(os.path.join(R, f"hpatches-geodesc-d{k}.json"))
        white = load(os.path.join(I, f"hpatches-geodesc-d{k}-whiten.json"))
        if plain and white:
            deltas[k] = [100 * (white["mean"][t] - plain["mean"][t]) for t in ("verification", "matching", "retrieval")]
    if deltas:
        wlog = os.path.join(I, "train-pca-whiten.log")
        fit = [l for l in open(wlog).read().splitlines() if l.startswith("PCA of model")] if os.path.exists(wlog) else []
        if all(min(d) > 0 for d in deltas.values()):
            verdict = "It helps on every task."
        elif all(max(d) < 0 for d in deltas.values()):
            verdict = "It does not help: worse on every task, so the shipped models/geodesc.pca stays unwhitened."
        else:
            verdict = "Mixed: better on some tasks, worse on others; the shipped models/geodesc.pca stays unwhitened."
        out += ["Whitening (`geodesc train-pca --whiten`: the same training images and settings, written to its own "
                "file and given by `--pca`" + ("; " + fit[-1].replace("PCA of model", "model") if fit else "") +
                "), whitened minus plain PCA in mAP points (verification / matching / retrieval): " +
                "; ".join(f"{k} dims {d[0]:+.1f} / {d[1]:+.1f} / {d[2]:+.1f}" for k, d in deltas.items()) + ". " +
                verdict, ""]
    rows = []
    for label, path in [("128 float", "homography-geodesc.json"), ("128 uint8", "homography-geodesc-uint8.json"),
                        ("64 float", "homography-geodesc-d64.json"), ("64 uint8", "homography-geodesc-d64-uint8.json"),
                        ("32 float", "homography-geodesc-d32.json"), ("32 uint8", "homography-geodesc-d32-uint8.json")]:
        j = load(os.path.join(R, path))
        if j:
            rows.append([label, f"{100 * j['overall']['matching_score']:.1f}", f"{100 * j['overall']['recall']:.1f}"])
    out += ["Oxford pairs (`eval homography --dims K`, mutual NN, no ratio test), %:", "",
            table(["dims", "matching score", "recall"], rows), ""]
    rows = []
    for label, path in [("128", "sfm-herzjesu-P8-geodesc.json"), ("128 uint8", "sfm-herzjesu-P8-geodesc-uint8.json"),
                        ("64", "sfm-herzjesu-P8-geodesc-d64.json"), ("64 uint8", "sfm-herzjesu-P8-geodesc-d64-uint8.json"),
                        ("32", "sfm-herzjesu-P8-geodesc-d32.json"), ("32 uint8", "sfm-herzjesu-P8-geodesc-d32-uint8.json")]:
        s = load(os.path.join(R, path))
        if s:
            acc = s.get("camera_accuracy", {})
            rows.append([label, f"{s['registered_images']}/{s['images']}", n(s["sparse_points"]), n(s["observations"]),
                         f"{s['mean_track_length']:.2f}", f"{s['mean_reprojection_error_px']:.2f}",
                         f"{acc.get('median_position_error', float('nan')):.4f}"])
    out += ["Herzjesu-P8 (`eval sfm --dims K`, no ratio test):", "",
            table(["dims", "registered", "points", "observations", "track length", "reproj. px", "median position error m"], rows), ""]
    todo = [name for name, f in [("Oxford pairs at 64 dims", "homography-geodesc-d64.json"),
                                 ("Oxford pairs at 32 dims", "homography-geodesc-d32.json"),
                                 ("Herzjesu SfM at 64 dims", "sfm-herzjesu-P8-geodesc-d64.json"),
                                 ("Herzjesu SfM at 32 dims", "sfm-herzjesu-P8-geodesc-d32.json"),
                                 ("HPatches-format 32 dims uint8", "hpatches-geodesc-d32-u8.json"),
                                 ("Oxford pairs at 64 dims uint8", "homography-geodesc-d64-uint8.json"),
                                 ("Oxford pairs at 32 dims uint8", "homography-geodesc-d32-uint8.json"),
                                 ("Herzjesu SfM at 64 dims uint8", "sfm-herzjesu-P8-geodesc-d64-uint8.json"),
                                 ("Herzjesu SfM at 32 dims uint8", "sfm-herzjesu-P8-geodesc-d32-uint8.json")]
            if not os.path.exists(os.path.join(R, f))]
    if todo:
        out += ["Not measured yet (in `scripts/run_benchmarks.sh`, which runs them where models/geodesc.pca exists): "
                + ", ".join(todo) + ".", ""]
    if not deltas:
        out += ["A whitened PCA (`train-pca --whiten`) is implemented but not measured.", ""]
    speed = load(os.path.join(I, "pca-matching-speed.json"))
    if speed:
        out += [f"Matching speed (`python3 scripts/pca_matching_speed.py`: `geodesc.match` of graf1 against graf3, "
                f"{speed['keypoints_a']} x {speed['keypoints_b']} descriptors, median of {speed['repeats']} interleaved "
                f"runs on {speed['cpu']}):", "",
                table(["dims", "median ms", "speed-up over 128"],
                      [[d, f"{1000 * t:.1f}", f"{speed['seconds']['128'] / t:.2f}x"] for d, t in speed["seconds"].items()]), ""]
    return out


def part1():
    out = ["## 1. Extreme viewpoints: affine view synthesis", ""]
    views = load(os.path.join(I, "views.json")) or {}  # scripts/slim_view_results.py
    names = sorted(k for k, v in views.items() if "views" in v)
    if not names:
        return out + ["(not measured)", ""]
    # views.json names no model: it was measured once, before the default changed.
    out += ["Measured in December 2026 with the default of then, model 0269be25 (now "
            "`models/l2net-geodesc-e2mean.gdm`). It has not been measured again for the current default.", ""]
    out += ["`geodesc match img1 imgN --geometry homography --gt-homography H1toNp --view-synthesis`: the plain "
            "match first; where it verifies fewer than 50 inliers, 17 synthetic views of each image (tilts √2, 2, "
            "2√2, rotations every 72/t degrees, 2,048 keypoints each; `describe/view_synthesis.h`) are matched "
            "view pair by view pair (mutual NN + the model's ratio within each pair), united, duplicates merged "
            "and verified by one homography RANSAC. Correct: within 3 px of the true homography; corner error: "
            "mean distance of image 1's corners under the fitted and the true homography (none: no homography).", ""]
    rows = []
    same = []
    for name in names:
        v = views[name]["views"]
        p = views[name].get("plain")
        vs = v["view_synthesis"]
        ce = lambda j: f"{j['corner_error_px']:.1f}" if j and "corner_error_px" in j else "none"
        target = any(name == f"{s}-1-{k}" for s in ("graf", "wall", "bark") for k in (4, 5, 6))
        if not vs["synthesised"]:
            if target:
                rows.append([name, f"{v['inliers']} / {v['correct']} / {ce(v)}", "not needed (the plain match)",
                             f"{vs['seconds_plain']:.0f}"])
            else:
                same.append(f"{name} ({vs['plain_inliers']})")
            continue
        rows.append([name, f"{p['inliers'] if p else '?'} / {p['correct'] if p else '?'} / {ce(p)}",
                     f"{v['inliers']} / {v['correct']} / {ce(v)}",
                     f"{vs['seconds_plain']:.0f} + {vs['seconds_views']:.0f}"])
    out += [table(["pair", "plain: inliers / correct / corner error px", "with views: inliers / correct / corner error px",
                   "seconds: plain + views"], rows), ""]
    if same:
        out += ["The other pairs measured verified 50 inliers or more in the plain match (their count in brackets) "
                "and are returned as they are, identical to the plain match, so none is worse: " + ", ".join(same) +
                ("." if len(names) >= 40 else ". Oxford pairs not listed were not run in the time available."), ""]
    out += extract_views(views)
    return out


def extract_views(views):
    """Part 1 through one feature set per image: extract / colmap-export --view-synthesis."""
    out = ["### One feature set per image: `extract` and `colmap-export --view-synthesis`", "",
           "`match --view-synthesis` matches the views pair by pair. `extract`, `colmap-export` and the Python "
           "`Extractor(view_synthesis=True)` instead write one feature set per image: the plain features, then, "
           "view by view (the same 17 views, 2,048 keypoints each), the keypoints found in the view, mapped back into "
           "the image and described in the view, less those within 2 px of a keypoint already kept at a scale ratio "
           "below 1.5 (so that the ratio test over the union does not meet one physical point twice; a view's own "
           "keypoints at several orientations stay, as in the plain features). Any matcher then takes the files "
           "as they are. Measured by `scripts/view_synthesis_bench.sh` (ratio 0.89, as the table above; correct "
           "within 3 px; corner error as above):", ""]
    rows = []
    for name in sorted(views):
        e, f = views[name].get("extract"), views[name].get("files")
        if not e:
            continue
        ce = lambda j: f"{j['corner_error_px']:.1f}" if j and "corner_error_px" in j else "none"
        cell = lambda j: f"{n(j['keypoints_a'])} / {n(j['inliers'])} / {n(j['correct'])} / {ce(j)}" if j else ""
        v = views[name].get("views")
        kept = "" if not v or v["view_synthesis"]["synthesised"] else " (its plain match: >= 50 inliers)"
        rows.append([name, cell(f), cell(e), f"{n(v['inliers'])} / {n(v['correct'])} / {ce(v)}{kept}" if v else ""])
    if rows:
        out += [table(["pair", "plain files: keypoints 1 / inliers / correct / corner px",
                       "files with views: keypoints 1 / inliers / correct / corner px",
                       "`match --view-synthesis`: inliers / correct / corner px"], rows), ""]
    t = load(os.path.join(I, "views-extract.json"))
    if t:
        rows = []
        for image, v in sorted(t["images"].items()):
            if "plain" in v and "views" in v:
                rows.append([image, n(v["plain"]["keypoints"]), n(v["views"]["keypoints"]), v["plain"]["seconds"],
                             v["views"]["seconds"], f"{v['views']['seconds'] / max(v['plain']['seconds'], 1):.1f}x"])
        out += [f"Extraction cost (`{t['command']}`, one image per process, whole-second wall times including "
                f"the model's loading, on {t['cpu']}, shared with other jobs):", "",
                table(["image", "keypoints plain", "keypoints with views", "seconds plain", "seconds with views",
                       "ratio"], rows), ""]
    sfm = load(os.path.join(I, "sfm-herzjesu-views.json"))
    if sfm:
        rows = []
        for label, key in [("plain", "plain"), ("with views", "views")]:
            x = sfm.get(key)
            if x:
                rows.append([label, n(x["keypoints"]), n(x["matches"]), f"{x['registered']}/{x['images']}",
                             n(x["points"]), n(x["observations"]), f"{x['track_length']:.2f}",
                             f"{x['reprojection_px']:.2f}", x["seconds"]])
        out += [f"Herzjesu-P8 through `{sfm['command']}` (the model's ratio, exhaustive pairs, COLMAP "
                "matches_importer + mapper; seconds: the whole command, wall):", "",
                table(["export", "keypoints", "matches", "registered", "points", "observations", "track length",
                       "reproj. px", "seconds"], rows), ""]
    return out


def main():
    lines = ["# Beyond the paper", "",
             "Generated by `scripts/beyond_the_paper_tables.py` from the JSON files that the commands below wrote "
             "(docs/results/beyond-the-paper/ and docs/results/); do not edit by hand. Measured on the 2-core development "
             "machine (AMD EPYC, Zen 5, AVX-512 + bf16), shared with other jobs: times are ratios measured in one run.",
             ""]
    for part in (part3, part4, part2, part1):
        lines += part()
    sys.stdout.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
