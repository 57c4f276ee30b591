#!/usr/bin/env python3
"""docs/TRAINING.md's walkthrough, run as written on a small real scene: the ```sh block of its section
"## The walkthrough", in a scratch clone of this checkout (build, models, configs and scripts linked in), with
only the paths and the step counts substituted. The photos are ../shared/data/train/bundler_kermit's 11, as two
scenes (kermit000-006 to train on, kermit007-010 held out), and the run takes 2 steps instead of 7,500. Then
every file the doc says a run writes must be there (snapshots aside: none at 2 steps), the scenes must be cut
at the shipped model's window, and the run must hold out the held-out scene. A few minutes on 2 cores.
Exits 77 (skipped), saying why, where ../shared is absent.
   usage: tests/docs/training_walkthrough.py [docs/TRAINING.md]   env: GEODESC_BUILD_DIR (default ROOT/build)"""
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
KERMIT = os.path.normpath(os.path.join(ROOT, "..", "shared", "data", "train", "bundler_kermit", "images"))
SKIPPED = 77
LINKED = ["models", "configs", "scripts"]
SCENES = {"kermit": range(0, 7), "kermit-held-out": range(7, 11)}
HELD_OUT = "kermit-held-out"


def fail(message):
    sys.exit(f"docs.training_walkthrough: {message}")


def walkthrough(doc):
    """The section's sh block, and its list of the files a run writes."""
    text = open(doc, encoding="utf-8").read()
    parts = text.split("\n## The walkthrough\n", 1)
    if len(parts) != 2:
        fail(f"{doc}: no section \"## The walkthrough\"")
    section = parts[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```sh\n(.*?)```", section, re.S)
    if len(blocks) != 1:
        fail(f"{doc}: the walkthrough has {len(blocks)} sh blocks, not one")
    writes = re.findall(r"^- `RUN/([^`]+)`(.*)$", section, re.M)
    if not writes:
        fail(f"{doc}: the walkthrough no longer lists what a run writes (\"- `RUN/...`\" lines)")
    return blocks[0], writes


def substitute(code, photos):
    """Only paths and step counts change; each must be where the doc had it."""
    subs = [
        (r"^photos=\S+", f"photos={photos}"),
        (r"^held_out=\S+", f"held_out={HELD_OUT}"),
        (r"steps=7500\b", "steps=2"),
        (r"lr_linear_from=4500\b", "lr_linear_from=1"),
        (r"IMG_0001\.jpg", "kermit007.jpg"),
        (r"IMG_0002\.jpg", "kermit008.jpg"),
    ]
    for pattern, value in subs:
        code, n = re.subn(pattern, value, code, flags=re.M)
        if n == 0:
            fail(f"docs/TRAINING.md: the walkthrough block has no match for {pattern!r}; update this test with it")
    return code


def assigned(code, name):
    m = re.search(rf"^{name}=(\S+)", code, re.M)
    if not m:
        fail(f"the walkthrough block no longer sets {name}=")
    return m[1]


def model_window(path):
    """window_k from a .gdm's JSON header (docs/FILE_FORMATS.md)."""
    raw = open(path, "rb").read()
    size = struct.unpack("<I", raw[12:16])[0]
    return json.loads(raw[16:16 + size])["window_k"]


def main():
    doc = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "docs", "TRAINING.md")
    build = os.path.abspath(os.environ.get("GEODESC_BUILD_DIR", os.path.join(ROOT, "build")))
    if not os.access(os.path.join(build, "geodesc"), os.X_OK):
        fail(f"{build}/geodesc: no such program (build first)")
    code, writes = walkthrough(doc)
    if not os.path.isdir(KERMIT):
        print(f"docs.training_walkthrough: SKIPPED: no {KERMIT} (real data lives in ../shared/data)")
        return SKIPPED
    top = tempfile.mkdtemp(prefix="training-walkthrough-")
    try:
        photos = os.path.join(top, "photos")
        for scene, numbers in SCENES.items():
            os.makedirs(os.path.join(photos, scene))
            for i in numbers:
                name = f"kermit{i:03d}.jpg"
                os.symlink(os.path.join(KERMIT, name), os.path.join(photos, scene, name))
        clone = os.path.join(top, "clone")
        os.mkdir(clone)
        os.symlink(build, os.path.join(clone, "build"))
        for name in LINKED:
            os.symlink(os.path.join(ROOT, name), os.path.join(clone, name))
        code = substitute(code, photos)
        start = time.time()
        r = subprocess.run(["bash", "-euo", "pipefail", "-c", code], cwd=clone, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
        if r.returncode != 0:
            print(r.stdout[-6000:], file=sys.stderr)
            fail(f"the walkthrough failed (exit {r.returncode}):\n{code}")
        print(f"docs.training_walkthrough: the walkthrough ran in {time.time() - start:.0f} s")
        work, run = (os.path.join(clone, assigned(code, n)) for n in ("work", "run"))
        missing = [f for f, note in writes if "snapshot_every" not in note and not os.path.exists(os.path.join(run, f))]
        if missing:
            fail(f"the run did not write {', '.join('RUN/' + f for f in missing)}")
        shipped = model_window(os.path.join(ROOT, "models", "geodesc.gdm"))
        for scene in SCENES:
            summary = json.load(open(os.path.join(work, scene, "dataset", "summary.json")))
            if abs(summary["window_k"] - shipped) > 1e-9:
                fail(f"{scene} was cut at window {summary['window_k']}, not the shipped model's {shipped}")
        if model_window(os.path.join(run, "last.gdm")) != shipped:
            fail("the run's model has another window than the shipped model")
        config = json.load(open(os.path.join(run, "config.json")))
        if config["validation_scenes"] != [HELD_OUT]:
            fail(f"the run held out {config['validation_scenes']}, not [{HELD_OUT!r}]")
        rows = open(os.path.join(run, "log.csv")).read().split()[1:]
        if len(rows) != 2 or not rows[-1].split(",")[-1]:
            fail(f"log.csv: {len(rows)} steps, last validated: {rows[-1:]}")
        if "inliers" not in r.stdout:
            fail("match printed no inlier count:\n" + r.stdout[-2000:])
    finally:
        shutil.rmtree(top, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
