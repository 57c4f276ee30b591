#!/usr/bin/env python3
"""Matches two images with GeoDesc from Python and draws the matches with the
CLI's drawing code (the picture `geodesc match --viz` writes).

    python3 examples/match_pair.py                      # graf1 / graf3 (Debian's opencv-doc)
    python3 examples/match_pair.py A.jpg B.jpg --out m.png --all

With a ground-truth homography (--homography, the default for graf1/graf3)
the matches are verified with a homography and the correct ones counted (3 px),
as `geodesc match --geometry homography --gt-homography H` does.
"""
import argparse

import cv2
import numpy as np

import geodesc

DATA = "/usr/share/doc/opencv-doc/examples/data"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    graf = [f"{DATA}/graf1.png", f"{DATA}/graf3.png"]
    parser.add_argument("images", nargs="*", default=graf,
                        help="two images (default: graf1.png graf3.png)")
    parser.add_argument("--homography", help="ground-truth homography A->B (default for graf: H1to3p.xml)")
    parser.add_argument("--model", help="model file (default: the shipped model)")
    parser.add_argument("--max-keypoints", type=int, default=8192)
    parser.add_argument("--out", default="graf1-graf3.png", help="the picture to write")
    parser.add_argument("--all", action="store_true", help="draw every match, the outliers apart")
    args = parser.parse_args()
    if len(args.images) != 2:
        parser.error("give two images")
    if args.images == graf and args.homography is None:
        args.homography = f"{DATA}/H1to3p.xml"

    images = [cv2.imread(path, cv2.IMREAD_COLOR) for path in args.images]
    for path, image in zip(args.images, images):
        if image is None:
            parser.error(f"{path}: not a readable image")
    extractor = geodesc.Extractor(model=args.model, max_keypoints=args.max_keypoints)
    fa, fb = (extractor.extract(image) for image in images)
    result = geodesc.match_features(fa, fb, geometry="homography" if args.homography else "fundamental")
    matches, inliers = result["matches"], result["inliers"]

    caption = f"geodesc: {int(inliers.sum())} inliers / {len(matches)} putative"
    if args.homography:
        h = geodesc.read_homography(args.homography)
        a = fa.keypoints[matches[:, 0], :2].astype(np.float64)
        projected = cv2.perspectiveTransform(a[None], h)[0]
        error = np.linalg.norm(projected - fb.keypoints[matches[:, 1], :2], axis=1)
        caption += f", {int(np.count_nonzero(error <= 3.0))} correct"
    print(f"keypoints {len(fa)} / {len(fb)}, {caption[len('geodesc: '):]}")
    picture = geodesc.draw_matches(images[0], fa, images[1], fb, matches, inliers, all_matches=args.all,
                                   caption=caption)
    if not cv2.imwrite(args.out, picture):
        raise SystemExit(f"{args.out}: cannot write the picture")
    print(f"picture: {args.out}")


if __name__ == "__main__":
    main()
