#!/usr/bin/env python3
"""docs/RECONSTRUCTION.md: the reconstruction path judged by ground truth, from its records:
the camera-accuracy study that chooses the defaults (training scenes), the sparse views of the
evaluation scenes, and the messy folder. Each section where its records exist; a section of
docs/RESULTS.md (scripts/results_report.sh appends it).

    usage: reconstruction_accuracy_report.py [RESULTS_DIR (default docs/results)]
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import camera_accuracy_table as cat  # noqa: E402


def read(path):
    with open(path) as f:
        return f.read().rstrip() + "\n"


def main(argv):
    root = argv[0] if argv else "docs/results"
    out = ["# Reconstruction judged by ground truth", ""]
    accuracy = os.path.join(root, "reconstruction-accuracy")
    if os.path.isdir(accuracy) and cat.read_results(accuracy):
        table = cat.read_results(accuracy)
        out += ["## Choosing the defaults by camera accuracy (training scenes)", "",
                "Rows, rule and flags: `configs/reconstruction/accuracy-rows.txt` (the rule was fixed before any "
                "row ran). Made by", "",
                "```sh",
                "ROWS_FILE=configs/reconstruction/accuracy-rows.txt OUT=docs/results/reconstruction-accuracy \\",
                "  WORK=work/accuracy scripts/reconstruction_study.sh entry-P10@3 entry-P10@2 entry-P10 \\",
                "  castle-P19@3 castle-P19@2 castle-P19 castle-P30@3 castle-P30@2 castle-P30",
                "scripts/camera_accuracy_table.py docs/results/reconstruction-accuracy --score",
                "```", "",
                "`SCENE@K` is every K-th photo of SCENE. Errors: median over the images of each model against "
                "the scene's ground-truth cameras after a similarity alignment (rotation in degrees, position "
                "in the ground truth's units).", "",
                cat.markdown(table, "colmap-colmap", 10.0, cat.score_rows(table, "colmap-colmap"))]
        conclusion = os.path.join(accuracy, "CONCLUSION.md")
        if os.path.exists(conclusion):
            out += [read(conclusion)]
    sparse = os.path.join(root, "sparse-views")
    if os.path.isdir(sparse) and cat.read_results(sparse):
        out += ["## Sparse views of the evaluation scenes", "",
                "Fountain and Herzjesu, all photos and every 2nd, 3rd and 4th, beside COLMAP's own pipeline; "
                "these scenes choose nothing (`configs/reconstruction/sparse-view-rows.txt`):", "",
                "```sh",
                "ROWS_FILE=configs/reconstruction/sparse-view-rows.txt OUT=docs/results/sparse-views \\",
                "  WORK=work/sparse-views scripts/reconstruction_study.sh herzjesu-P8@3 fountain-P11@4 \\",
                "  herzjesu-P8@2 fountain-P11@3 herzjesu-P8@4 fountain-P11@2 herzjesu-P8 fountain-P11",
                "```", "",
                cat.markdown(cat.read_results(sparse), "colmap-colmap", 10.0)]
    messy = os.path.join(root, "messy-folder", "TABLE.md")
    if os.path.exists(messy):
        out += ["## A messy folder", "",
                "Two unrelated training scenes and five distractors in one folder (`scripts/messy_folder_benchmark.sh`):",
                "", read(messy)]
    sys.stdout.write("\n".join(out))


if __name__ == "__main__":
    main(sys.argv[1:])
