#!/usr/bin/env python3
"""How much of the Oxford matching score the keypoint frames cost.

For each Oxford pair (img1 against img2..img6) the features are extracted as
`geodesc eval homography` extracts them, and matched by mutual nearest
neighbours (no ratio), correct within 3 px under the true homography. Then the
imgN keypoints that are the true partner of an img1 keypoint (within 3 px, the
one of nearest orientation, one to one) are described again with a frame carried
from img1 by the homography instead of their detected one:
  detected      the benchmark as it is, with the keypoint frames of --frames;
  orientation   the carried orientation, the detected position, scale (and shape);
  frame         position, scale (sigma x sqrt det J) and orientation all carried
                (a similarity frame: the exact frame of the sift option);
  affine        img1's frame carried whole, J F (the exact frame of an affine option,
                and the ceiling of any frame with the viewpoint's distortion undone).
Only the partners' frames change (every other keypoint, the distractors, keeps
its own), so the score with carried frames is what a descriptor would reach if
the detector's frames were exact: the difference is what the frames cost, and
what is left is the descriptor's (with the viewpoint's affine distortion still
in the patches). Also prints how far the detected frames are off.

With --ratio the matches also pass Lowe's test, as in `geodesc match` (graf 1-3 at
the model's calibrated ratio is then what the issue's graf target counts).

With --frames F the detected row is that option's (`geodesc extract --frames`), so
the rows show how much of the detected-to-exact gap each option closes.

  usage: scripts/frame_oracle.py [--descriptor geodesc|sift|...] [--model M] [--frames F] [--domain-pooling N]
                                 [--ratio R] [--sequences S ...] [--json OUT]
         (../shared/data/eval/oxford by default; needs `import geodesc`, numpy, cv2)
"""
import argparse
import json
import pathlib
import sys

import cv2
import numpy as np

import geodesc


def carried_frames(kp, H):
    """img1 keypoints (N x 4: x, y, sigma, orientation) carried into imgN by H."""
    x, y = kp[:, 0].astype(np.float64), kp[:, 1].astype(np.float64)
    p = H @ np.stack([x, y, np.ones_like(x)])
    u, v, w = p[0] / p[2], p[1] / p[2], p[2]
    j00 = (H[0, 0] - u * H[2, 0]) / w
    j01 = (H[0, 1] - u * H[2, 1]) / w
    j10 = (H[1, 0] - v * H[2, 0]) / w
    j11 = (H[1, 1] - v * H[2, 1]) / w
    det = j00 * j11 - j01 * j10
    c, s = np.cos(kp[:, 3]), np.sin(kp[:, 3])
    theta = np.arctan2(j10 * c + j11 * s, j00 * c + j01 * s)
    return np.stack([u, v, kp[:, 2] * np.sqrt(np.abs(det)), theta], axis=1)


def jacobians(kp, H):
    """The homography's Jacobian at each img1 keypoint (N x 2 x 2)."""
    x, y = kp[:, 0].astype(np.float64), kp[:, 1].astype(np.float64)
    p = H @ np.stack([x, y, np.ones_like(x)])
    u, v, w = p[0] / p[2], p[1] / p[2], p[2]
    j = np.empty((len(x), 2, 2))
    j[:, 0, 0] = (H[0, 0] - u * H[2, 0]) / w
    j[:, 0, 1] = (H[0, 1] - u * H[2, 1]) / w
    j[:, 1, 0] = (H[1, 0] - v * H[2, 0]) / w
    j[:, 1, 1] = (H[1, 1] - v * H[2, 1]) / w
    return j


def carried_affine(kp, affine, H):
    """img1's full frames carried into imgN: N x 6 rows (x, y, and J F as a11, a12, a21, a22)."""
    c = carried_frames(kp, H)
    f = jacobians(kp, H) @ affine.astype(np.float64)
    return np.concatenate([c[:, :2], f.reshape(-1, 4)], axis=1)


def partners(pa, kb, threshold):
    """One-to-one true partners: for each img1 keypoint (carried frame pa) the imgN
    keypoint within `threshold` px whose orientation is nearest the carried one
    (SIFT puts several orientations on one position: the nearest in position may
    be another of them), contested ones kept by the nearer in orientation."""
    a, b = pa[:, :2].astype(np.float64), kb[:, :2].astype(np.float64)
    d2 = (a * a).sum(1)[:, None] + (b * b).sum(1)[None, :] - 2 * a @ b.T
    turn = np.abs((kb[None, :, 3] - pa[:, None, 3] + np.pi) % (2 * np.pi) - np.pi)
    cost = np.where(d2 <= threshold ** 2, turn, np.inf)
    j = cost.argmin(1)
    best = cost[np.arange(len(pa)), j]
    taken, out = set(), {}
    for i in np.argsort(best):
        if not np.isfinite(best[i]):
            break
        if j[i] in taken:
            continue
        taken.add(j[i])
        out[i] = j[i]
    return out


def mutual_nn(da, db, ratio=0.0):
    """Mutual nearest neighbours (unit descriptors), and where 0 < ratio < 1 Lowe's
    test on the first set's side as `geodesc match` applies it: d1 <= ratio * d2."""
    sim = da.astype(np.float32) @ db.astype(np.float32).T
    ab, ba = sim.argmax(1), sim.argmax(0)
    i = np.arange(len(da))
    keep = ba[ab] == i
    if 0 < ratio < 1 and sim.shape[1] >= 2:
        top2 = -np.partition(-sim, 1, axis=1)[:, :2]
        d1, d2 = (np.sqrt(np.maximum(0.0, 2.0 - 2.0 * top2[:, k])) for k in (0, 1))
        keep &= d1 <= ratio * d2
    return i[keep], ab[keep]


def correct(da, pa, kb, db, threshold, ratio=0.0):
    """Correct matches, as eval homography counts them for its matching score:
    mutual NN (and the ratio test) within `threshold` px, pa being img1's
    keypoints carried into imgN by the true homography."""
    i, j = mutual_nn(da, db, ratio)
    return int((np.hypot(pa[i, 0] - kb[j, 0], pa[i, 1] - kb[j, 1]) <= threshold).sum())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--oxford", default=str(pathlib.Path(__file__).resolve().parents[1] / "../shared/data/eval/oxford"))
    ap.add_argument("--descriptor", default="geodesc")
    ap.add_argument("--model", default=None)
    ap.add_argument("--domain-pooling", type=int, default=1, help="geodesc, tfeat: windows pooled (1: off)")
    ap.add_argument("--frames", default="sift", help="the keypoint frames of the detected row (geodesc extract --frames)")
    ap.add_argument("--sequences", nargs="*", default=None, help="only these Oxford sequences (default: all)")
    ap.add_argument("--threshold", type=float, default=3.0)
    ap.add_argument("--ratio", type=float, default=0.0,
                    help="Lowe's ratio on top of the mutual check, as `geodesc match` (0: off, as eval homography)")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    root = pathlib.Path(args.oxford)
    if not root.is_dir():
        sys.exit(f"frame_oracle: no Oxford sequences at {root}")
    ex = geodesc.Extractor(model=args.model if args.descriptor == "geodesc" else None, descriptor=args.descriptor,
                           domain_pooling=args.domain_pooling, frames=args.frames)
    rows, turn, scale = [], [], []
    for seq in sorted(p for p in root.iterdir() if (p / "img1.png").exists()):
        if args.sequences and seq.name not in args.sequences:
            continue
        img1 = cv2.imread(str(seq / "img1.png"), cv2.IMREAD_GRAYSCALE)
        fa = ex.extract(img1)
        for n in range(2, 7):
            img = cv2.imread(str(seq / f"img{n}.png"), cv2.IMREAD_GRAYSCALE)
            H = geodesc.read_homography(str(seq / f"H1to{n}p.xml"))
            fb = ex.extract(img)
            kb = np.array(fb.keypoints, dtype=np.float32)
            size_b = (img.shape[1], img.shape[0])
            carried = carried_frames(fa.keypoints, H)
            pairs = partners(carried, kb, args.threshold)
            ia = np.array(list(pairs.keys()), dtype=int)
            ib = np.array(list(pairs.values()), dtype=int)
            if len(ia):
                dturn = np.abs((kb[ib, 3] - carried[ia, 3] + np.pi) % (2 * np.pi) - np.pi) * 180 / np.pi
                turn.extend(dturn.tolist())
                scale.extend(np.abs(np.log2(kb[ib, 2] / carried[ia, 2])).tolist())
            w, h = size_b
            inside = int(((carried[:, 0] >= 0) & (carried[:, 1] >= 0) & (carried[:, 0] <= w - 1) &
                          (carried[:, 1] <= h - 1)).sum())
            # The most a one-to-one matching can score: every partner matched.
            result = {"sequence": seq.name, "target": n, "features": len(fa), "inside": inside, "partners": len(ia),
                      "ceiling": len(ia) / max(1, inside), "correct": {}}
            # Partner rows as N x 6 affine keypoints (x, y, frame), so that shapes survive.
            affine_b = np.concatenate([kb[:, :2], fb.affine.reshape(-1, 4)], axis=1)
            for name in ("detected", "orientation", "frame", "affine"):
                k2, d2 = kb, fb.descriptors
                if name == "orientation" and len(ia):
                    # The detected frame turned so that its first axis points along the carried orientation.
                    k2 = affine_b.copy()
                    f = fb.affine[ib].astype(np.float64)
                    turn_by = carried[ia, 3] - np.arctan2(f[:, 1, 0], f[:, 0, 0])
                    c, s = np.cos(turn_by), np.sin(turn_by)
                    r = np.stack([np.stack([c, -s], 1), np.stack([s, c], 1)], 1)
                    k2[ib, 2:] = (r @ f).reshape(-1, 4)
                elif name == "frame" and len(ia):
                    k2 = kb.copy()
                    k2[np.ix_(ib, [0, 1, 2, 3])] = carried[np.ix_(ia, [0, 1, 2, 3])]
                elif name == "affine" and len(ia):
                    k2 = affine_b.copy()
                    k2[ib] = carried_affine(fa.keypoints[ia], fa.affine[ia], H)
                if k2 is not kb:
                    d2 = ex.describe(img, k2.astype(np.float32)).descriptors
                result["correct"][name] = correct(fa.descriptors, carried, k2, d2, args.threshold, args.ratio)
                result[name] = result["correct"][name] / max(1, inside)
            rows.append(result)
            print(f"{seq.name} 1-{n}: partners {len(ia):5d}  correct {result['correct']['detected']:5d} -> frame "
                  f"{result['correct']['frame']:5d}  MS detected {100 * result['detected']:5.1f}  "
                  f"orientation {100 * result['orientation']:5.1f}  frame {100 * result['frame']:5.1f}  "
                  f"affine {100 * result['affine']:5.1f}", flush=True)
    mean = {k: float(np.mean([r[k] for r in rows])) for k in ("detected", "orientation", "frame", "affine", "ceiling")}
    turn, scale = np.array(turn), np.array(scale)
    frames = {"partners": int(len(turn)), "orientation_error_median_deg": float(np.median(turn)),
              "orientation_error_above_15deg": float((turn > 15).mean()),
              "orientation_error_above_30deg": float((turn > 30).mean()),
              "scale_error_median_log2": float(np.median(scale)),
              "scale_error_above_0.25_log2": float((scale > 0.25).mean())}
    print(f"mean MS ({args.frames} frames): detected {100 * mean['detected']:.1f}, orientation carried "
          f"{100 * mean['orientation']:.1f}, frame carried {100 * mean['frame']:.1f}, affine frame carried "
          f"{100 * mean['affine']:.1f}; ceiling (every partner matched) {100 * mean['ceiling']:.1f}")
    print("detected frames of the true partners: " + ", ".join(f"{k} {v:.3g}" for k, v in frames.items()))
    if args.json:
        out = {"benchmark": "frame_oracle", "descriptor": args.descriptor, "model_id": ex.model_id if args.descriptor == "geodesc" else "",
               "threshold_px": args.threshold, "ratio": args.ratio, "domain_pooling": args.domain_pooling,
               "frames": args.frames,
               "sequences": args.sequences or "all", "mean": mean, "frames": frames, "pairs": rows}
        pathlib.Path(args.json).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
