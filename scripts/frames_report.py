#!/usr/bin/env python3
"""docs/FRAMES.md: the keypoint frame options (`--frames`) measured on the same SIFT
keypoints and the same descriptor, from the records of scripts/frames_benchmark.sh
(docs/results/frames/): Oxford matching score and recall, graf 1-2 .. 1-6 through
`geodesc match`, the frame oracle's reading, the choice on the validation scenes
(scripts/frames_validation.sh) and the frame stage's cost (`geodesc bench speed`).
A section of docs/RESULTS.md (scripts/results_report.sh appends it).

    usage: frames_report.py [RESULTS_DIR (default docs/results)]
"""
import json
import os
import re
import sys

OPTIONS = ["sift", "upright", "baumberg", "orinet", "affnet", "affnet+orinet", "ours-orinet", "ours-affnet", "ours"]
PHOTOMETRIC = ["leuven", "ubc", "bikes", "trees"]


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def pct(x):
    return "" if x is None else f"{100 * x:.1f}"


def main(argv):
    root = argv[0] if argv else "docs/results"
    R = os.path.join(root, "frames")
    tag = lambda f: f.replace("+", "-")
    rows = []
    for f in OPTIONS:
        h = load(os.path.join(R, f"homography-{tag(f)}.json"))
        graf = {k: load(os.path.join(R, f"graf1-{k}-{tag(f)}.json")) for k in range(2, 7)}
        oracle = load(os.path.join(R, f"frame-oracle-frames-{tag(f)}.json"))
        oracle_graf = load(os.path.join(R, f"frame-oracle-frames-{tag(f)}-graf-ratio.json"))
        if f == "sift" and h and h.get("model"):
            # The same oracle run before the frame options, for the same model (no affine row).
            model = str(h["model"])[:8]
            oracle = oracle or load(os.path.join(R, f"frame-oracle-{model}.json"))
            oracle_graf = oracle_graf or load(os.path.join(R, f"frame-oracle-{model}-graf-ratio.json"))
        if h or any(graf.values()) or oracle:
            rows.append((f, h, graf, oracle, oracle_graf))
    out = ["# Keypoint frames", "",
           "Each option sets the frames of the same SIFT keypoints (positions and scales kept, none dropped; "
           "upright and the OriNet options detect upright, so SIFT's extra orientations at one point collapse "
           "into one keypoint) and the shipped model describes them. The evaluation sets choose nothing. Made by",
           "", "```sh", "scripts/frames_benchmark.sh          # every option; one JSON per option and measurement",
           "scripts/frames_validation.sh         # the choice, on the validation scenes' real pairs",
           "geodesc bench speed IMAGE --keypoints 8192   # the frame stage's cost", "```", ""]
    if not rows:
        out.append("No records yet in docs/results/frames/.")
        sys.stdout.write("\n".join(out) + "\n")
        return
    base = next((r for r in rows if r[0] == "sift"), None)
    out += ["## Oxford and graf", "",
            "Oxford: matching score and recall over the 40 pairs (`geodesc eval homography --frames F`); the "
            "worst change of one sequence's score against sift frames; graf 1-k: correct matches through "
            "`geodesc match` at the model's ratio (3 px under the true homography).", "",
            "| frames | Oxford MS % | recall % | worst sequence vs sift | photometric (leuven, ubc, bikes, trees) vs sift "
            "| graf 1-2 | 1-3 | 1-4 | 1-5 | 1-6 |",
            "| --- | ---: | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: |"]
    for f, h, graf, _, _ in rows:
        ms = rec = worst = photo = ""
        if h:
            ms, rec = pct(h["overall"]["matching_score"]), pct(h["overall"]["recall"])
            if base and base[1] and f != "sift":
                d = {s: 100 * (v["matching_score"] - base[1]["sequences"][s]["matching_score"])
                     for s, v in h["sequences"].items() if s in base[1]["sequences"]}
                s = min(d, key=d.get)
                worst = f"{s} {d[s]:+.1f}"
                photo = ", ".join(f"{d[s]:+.1f}" for s in PHOTOMETRIC if s in d)
        g = [str(graf[k]["correct"]) if graf[k] else "" for k in range(2, 7)]
        out.append(f"| {f} | {ms} | {rec} | {worst} | {photo} | " + " | ".join(g) + " |")
    sfm_rows = []
    for scene in ("fountain-P11", "herzjesu-P8"):
        sift_descriptor = load(os.path.join(R, f"sfm-{scene}-sift-descriptor.json"))
        for f in ["SIFT descriptor"] + OPTIONS:
            r = sift_descriptor if f == "SIFT descriptor" else load(os.path.join(R, f"sfm-{scene}-{tag(f)}.json"))
            if r:
                sfm_rows.append((scene, f, r, sift_descriptor))
    if sfm_rows:
        out += ["", "## SfM (Fountain, Herzjesu)", "",
                "`geodesc eval sfm --frames F` (the paper's protocol: 8,192 keypoints, mutual nearest neighbours, no "
                "ratio test, COLMAP's verification and mapper, one mapping run); points against the SIFT descriptor "
                "through the same path (`--descriptor sift`, its own frames); cameras against the ground truth "
                "(centres aligned by a least-squares similarity).", "",
                "| scene | frames | registered | points | x SIFT descriptor | observations | median rotation error deg "
                "| median position error m |",
                "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |"]
        for scene, f, r, base_r in sfm_rows:
            ratio = f"{r['sparse_points'] / base_r['sparse_points']:.2f}" if base_r else ""
            ca = r.get("camera_accuracy") or {}
            rot = f"{ca['median_rotation_error_deg']:.3f}" if "median_rotation_error_deg" in ca else ""
            pos = f"{ca['median_position_error']:.4f}" if "median_position_error" in ca else ""
            out.append(f"| {scene} | {f} | {r['registered_images']}/{r['images']} | {r['sparse_points']:,} | {ratio} | "
                       f"{r['observations']:,} | {rot} | {pos} |")
    out += ["", "## The frame oracle", "",
            "`scripts/frame_oracle.py --frames F`: the Oxford matching score (mutual nearest neighbours, no ratio) "
            "with each option's detected frames, then with the true partners' frames replaced by the frame the "
            "homography carries from img1: its orientation only, its similarity frame (position, scale, "
            "orientation), or the whole affine frame J F. *Gap closed*: how much of the distance from sift's "
            "detected frames to the exact similarity frame (sift's `frame` row) the option's detected frames cover. "
            "graf: correct matches of 1-3 .. 1-6 at the model's ratio, detected -> exact affine frame (* the exact "
            "similarity frame, in records made before the affine row).", "",
            "| frames | detected | orientation carried | similarity frame | affine frame | gap closed | "
            "median orientation error (deg) | > 15 deg | graf 1-3 | 1-4 | 1-5 | 1-6 |",
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- | --- | --- |"]
    b = base[3]["mean"] if base and base[3] else None
    for f, _, _, oracle, og in rows:
        if not oracle:
            continue
        m, fr = oracle["mean"], oracle["frames"]
        gap = ""
        if b and b["frame"] > b["detected"]:
            gap = f"{100 * (m['detected'] - b['detected']) / (b['frame'] - b['detected']):.0f} %"
        graf = ["", "", "", ""]
        if og:
            by = {p["target"]: p["correct"] for p in og["pairs"]}
            # Records made before the affine row give the similarity frame's count (marked *).
            graf = [f"{by[k]['detected']} -> " + (str(by[k]["affine"]) if "affine" in by[k] else f"{by[k]['frame']}*")
                    if k in by else "" for k in range(3, 7)]
        out.append(f"| {f} | {pct(m['detected'])} | {pct(m['orientation'])} | {pct(m['frame'])} | "
                   f"{pct(m.get('affine'))} | {gap} | {fr['orientation_error_median_deg']:.1f} | "
                   f"{100 * fr['orientation_error_above_15deg']:.1f} % | " + " | ".join(graf) + " |")
    choice = os.path.join(R, "validation", "CHOICE.md")
    if os.path.exists(choice):
        out += ["", "## The choice on the validation scenes", "", open(choice).read().rstrip()]
    speeds = [os.path.join(R, f) for f in ("bench-speed-8192.txt", "bench-speed.txt") if os.path.exists(os.path.join(R, f))]
    if speeds:
        out += ["", "## Cost", "", "`geodesc bench speed IMAGE --keypoints 8192 --no-colmap` (medians of 5; each frame "
                "option timed on the same keypoints, beside the GeoDesc extraction total of the same run):"]
    for speed in speeds:
        text = open(speed).read()
        cpu = re.search(r"^CPU: (.*)$", text, re.M)
        image = re.search(r"^image (\S+), (\d+) keypoints", text, re.M)
        lines = [l.strip() for l in text.splitlines() if "frame stage" in l or "extraction total" in l]
        what = f"{image.group(1)} image, {image.group(2)} keypoints" if image else os.path.basename(speed)
        out += ["", f"{what}{', ' + cpu.group(1) if cpu else ''} (`{os.path.relpath(speed, root)}`):", "", "```"] + \
            lines + ["```"]
    conclusion = os.path.join(R, "CONCLUSION.md")
    if os.path.exists(conclusion):
        out += ["", open(conclusion).read().rstrip()]
    sys.stdout.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main(sys.argv[1:])
