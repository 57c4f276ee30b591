#!/usr/bin/env python3
"""Tables of reconstruction records (`geodesc eval sfm --json`, as scripts/reconstruction_study.sh
writes them: RESULTS/<scene>/<row>-<descriptor>.json) judged by camera accuracy against ground truth.

Per scene and row: registered images, points, observations, median rotation and position errors
(mean of the mapping runs, with their range), wall time. A model whose median rotation error is
above --wrong-deg is marked wrong: it looks complete and its cameras cannot be trusted.

--score applies the camera-accuracy rule (configs/reconstruction/accuracy-rows.txt): a row's
score is the mean over the scenes of its median rotation and position errors, each divided by the
baseline's on the same scene; a row that registers fewer images than the baseline on a scene
(mean of the runs), or has no accuracy there, is out. The lowest score wins; scores within 2 % of
it are decided by points + observations.

    usage: camera_accuracy_table.py RESULTS [--baseline colmap-colmap] [--score] [--out FILE.md]
"""
import argparse
import glob
import json
import os
import re
import sys


def runs_of(record):
    """Every mapping run of a record: (registered, points, observations, rotation deg, position)."""
    runs = record.get("mapping_runs") or [{
        "registered_images": record.get("registered_images", 0),
        "sparse_points": record.get("sparse_points", 0),
        "observations": record.get("observations", 0),
        "camera_accuracy": record.get("camera_accuracy"),
    }]
    out = []
    for r in runs:
        acc = r.get("camera_accuracy") or {}
        out.append((r.get("registered_images", 0), r.get("sparse_points", 0), r.get("observations", 0),
                    acc.get("median_rotation_error_deg"), acc.get("median_position_error")))
    return out


def mean(values):
    return sum(values) / len(values) if values else None


def summarise(record):
    runs = runs_of(record)
    rot = [r[3] for r in runs if r[3] is not None]
    pos = [r[4] for r in runs if r[4] is not None]
    seconds = record.get("seconds", {})
    return {
        "images": record.get("images", 0),
        "runs": len(runs),
        "registered": mean([r[0] for r in runs]),
        "points": mean([r[1] for r in runs]),
        "points_range": (min(r[1] for r in runs), max(r[1] for r in runs)),
        "observations": mean([r[2] for r in runs]),
        # A run without accuracy (under 3 images registered) leaves the figure undefined.
        "rotation": mean(rot) if len(rot) == len(runs) else None,
        "rotation_range": (min(rot), max(rot)) if rot else None,
        "position": mean(pos) if len(pos) == len(runs) else None,
        "position_range": (min(pos), max(pos)) if pos else None,
        "seconds": sum(v for v in seconds.values() if isinstance(v, (int, float))),
    }


def scene_key(scene):
    """castle-P19, castle-P19@2, castle-P19@3, ...: a scene's subsets after it."""
    base, _, k = scene.partition("@")
    return (base, int(k) if k else 1)


def read_results(root):
    """{scene: {row: summary}}; a record's row is its file name without .json."""
    table = {}
    for path in sorted(glob.glob(os.path.join(root, "*", "*.json"))):
        scene = os.path.basename(os.path.dirname(path))
        row = os.path.basename(path)[:-len(".json")]
        with open(path) as f:
            summary = summarise(json.load(f))
        # `geodesc eval consistency`'s record of the same run, where the study made one.
        consistency = os.path.join(os.path.dirname(path), "consistency", row + ".json")
        if os.path.exists(consistency):
            with open(consistency) as f:
                shares = json.load(f).get("verified_matches", {}).get("fraction_above_px", {})
            summary["off_geometry"] = shares.get("4")
        table.setdefault(scene, {})[row] = summary
    # A pipeline that made no model (reconstruction_study.sh records its error line).
    for path in sorted(glob.glob(os.path.join(root, "*", "*.failed"))):
        scene = os.path.basename(os.path.dirname(path))
        row = os.path.basename(path)[:-len(".failed")]
        with open(path) as f:
            table.setdefault(scene, {})[row] = {"failed": f.read().strip() or "failed"}
    return dict(sorted(table.items(), key=lambda item: scene_key(item[0])))


def score_rows(table, baseline):
    """{row: (score or None, reason it is out or '', points + observations)} by the rule."""
    rows = sorted({row for per_scene in table.values() for row in per_scene if row != baseline})
    scores = {}
    for row in rows:
        ratios, volume, out = [], 0.0, ""
        for scene, per_scene in table.items():
            base = per_scene.get(baseline)
            if base is None or base.get("failed") or base["rotation"] is None or base["position"] is None:
                continue  # the baseline gives no reference on this scene
            s = per_scene.get(row)
            if s is None:
                out = out or f"not run on {scene}"
                continue
            if s.get("failed"):
                out = out or f"{scene}: no model"
                continue
            if s["registered"] < base["registered"]:
                out = out or f"{scene}: {s['registered']:.1f} images registered against {base['registered']:.1f}"
                continue
            if s["rotation"] is None or s["position"] is None:
                out = out or f"{scene}: no camera accuracy"
                continue
            ratios += [s["rotation"] / base["rotation"], s["position"] / base["position"]]
            volume += s["points"] + s["observations"]
        scores[row] = (None if out or not ratios else mean(ratios), out, volume)
    return scores


def winner(scores):
    valid = {row: s for row, s in scores.items() if s[0] is not None}
    if not valid:
        return None
    best = min(s[0] for s in valid.values())
    tied = [row for row, s in valid.items() if s[0] <= best * 1.02]
    return max(tied, key=lambda row: valid[row][2])


def fmt_range(value, span, digits):
    if value is None:
        return "-"
    text = f"{value:.{digits}f}"
    if span and span[1] - span[0] > 0:
        text += f" ({span[0]:.{digits}f}-{span[1]:.{digits}f})"
    return text


def markdown(table, baseline, wrong_deg, scores=None):
    lines = []
    if scores is not None:
        best = winner(scores)
        scenes = [s for s in table if baseline in table[s] and not table[s][baseline].get("failed")]
        lines.append("| row | score (x " + baseline + ") | " + " | ".join(scenes) + " |")
        lines.append("| --- | --- |" + " --- |" * len(scenes))
        for row, (score, out, _) in sorted(scores.items(), key=lambda kv: (kv[1][0] is None, kv[1][0] or 0)):
            cells = []
            for scene in scenes:
                s, b = table[scene].get(row), table[scene][baseline]
                if s is None or s.get("failed") or s["rotation"] is None or b["rotation"] is None:
                    cells.append("-")
                else:
                    cells.append(f"{s['rotation'] / b['rotation']:.2f} / {s['position'] / b['position']:.2f}")
            head = f"**{score:.3f}** (wins)" if row == best else (f"{score:.3f}" if score is not None else "out: " + out)
            lines.append(f"| {row} | {head} | " + " | ".join(cells) + " |")
        lines.append("")
        lines.append("Each scene's cell: median rotation error / median position error, each divided by the "
                     "baseline's; the score is the mean of every cell's two figures.")
        lines.append("")
    failures = []
    lines.append("| scene | row | registered | points | observations | rotation error, deg | position error | "
                 "off-geometry | wall s |")
    lines.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for scene, per_scene in table.items():
        for row, s in sorted(per_scene.items(), key=lambda kv: (kv[0] != baseline, kv[0])):
            if s.get("failed"):
                lines.append(f"| {scene} | {row} | **no model** | | | | | | |")
                failures.append(f"{scene}, {row}: {s['failed']}")
                continue
            wrong = s["rotation_range"] is not None and s["rotation_range"][1] > wrong_deg
            rotation = fmt_range(s["rotation"], s["rotation_range"], 2) + (" **wrong**" if wrong else "")
            off = "-" if s.get("off_geometry") is None else f"{100 * s['off_geometry']:.1f} %"
            lines.append(f"| {scene} | {row} | {s['registered']:.1f}/{s['images'] or '?'} | "
                         f"{fmt_range(s['points'], s['points_range'], 0)} | {s['observations']:.0f} | {rotation} | "
                         f"{fmt_range(s['position'], s['position_range'], 4)} | {off} | {s['seconds']:.0f} |")
    lines.append("")
    lines.append(f"Means of the mapping runs (range in brackets). **wrong**: a run's median rotation error is "
                 f"above {wrong_deg:g} degrees, a model that looks complete and whose cameras cannot be trusted. "
                 "Off-geometry: the share of the first run's verified matches more than 4 px from the true "
                 "epipolar lines (`geodesc eval consistency`).")
    if failures:
        lines.append("")
        lines.append("No model: " + "; ".join(failures) + ". A scene whose baseline made no model is left out of "
                     "the score.")
    return "\n".join(lines) + "\n"


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("results")
    p.add_argument("--baseline", default="colmap-colmap")
    p.add_argument("--score", action="store_true", help="apply the camera-accuracy rule and name the winner")
    p.add_argument("--wrong-deg", type=float, default=10.0)
    p.add_argument("--out", help="write the markdown here (default: stdout)")
    args = p.parse_args(argv)
    if not os.path.isdir(args.results):
        sys.exit(f"camera_accuracy_table.py: {args.results}: no such results folder")
    table = read_results(args.results)
    if not table:
        sys.exit(f"camera_accuracy_table.py: {args.results}: no records")
    scores = score_rows(table, args.baseline) if args.score else None
    text = markdown(table, args.baseline, args.wrong_deg, scores)
    if args.out:
        tmp = args.out + ".tmp"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, args.out)
    else:
        sys.stdout.write(text)
    if scores is not None:
        print(f"winner: {winner(scores)}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
