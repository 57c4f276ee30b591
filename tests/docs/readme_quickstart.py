#!/usr/bin/env python3
"""The README's quick start, followed as written: each numbered step's code blocks run in order in a scratch
clone (the build, models and configs of this checkout linked in, `../shared` beside it where this checkout has
one), and every `out/...` file its text says the step writes must exist afterwards. The install step
(`scripts/setup.sh`) is not run: CI has just run it, and this build is what it made. A step that reads
`../shared` is skipped, with the reason, where there is none; the test then exits 77 (skipped) if the rest
passed.
   usage: tests/docs/readme_quickstart.py [README.md]   env: GEODESC_BUILD_DIR (default ROOT/build),
          GEODESC_PYTHON (the interpreter of the Python step; default this one)"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SKIPPED = 77
INSTALL = "scripts/setup.sh"
LINKED = ["models", "configs", "scripts", "examples"]  # what a clone has that the quick start may read


def steps(readme):
    """[(title, [(language, code)], [files it writes])] of the "## Quick start" section."""
    text = open(readme, encoding="utf-8").read()
    parts = text.split("\n## Quick start\n", 1)
    if len(parts) != 2:
        sys.exit(f"{readme}: no section \"## Quick start\"")
    section = parts[1].split("\n## ", 1)[0]
    found = []
    for chunk in re.split(r"\n(?=\*\*\d+\. )", section)[1:]:
        title = re.match(r"\*\*(\d+\.[^*]*)\*\*", chunk)[1].strip()
        blocks = re.findall(r"```(\w+)\n(.*?)```", chunk, re.S)
        prose = re.sub(r"```.*?```", "", chunk, flags=re.S)
        files = re.findall(r"`(out/[^`\s]+)`", prose)
        found.append((title, blocks, files))
    return found


def scratch_clone(build):
    """A clone-shaped scratch folder: links, no copies, so nothing is written into this checkout."""
    top = tempfile.mkdtemp(prefix="readme-quickstart-")
    clone = os.path.join(top, "clone")
    os.mkdir(clone)
    os.symlink(build, os.path.join(clone, "build"))
    for name in LINKED:
        os.symlink(os.path.join(ROOT, name), os.path.join(clone, name))
    shared = os.path.normpath(os.path.join(ROOT, "..", "shared"))
    if os.path.isdir(shared):
        os.symlink(shared, os.path.join(top, "shared"))
    return top, clone


def run_step(title, blocks, clone, env):
    for language, code in blocks:
        lines = [l for l in code.splitlines() if l.strip() != INSTALL]
        if not any(l.strip() and not l.lstrip().startswith("#") for l in lines):
            continue
        code = "\n".join(lines) + "\n"
        if language == "sh":
            cmd = ["bash", "-euo", "pipefail", "-c", code]
        elif language == "python":
            cmd = [os.environ.get("GEODESC_PYTHON", sys.executable), "-c", code]
        else:
            sys.exit(f"step '{title}': a ```{language} block; the test runs sh and python")
        r = subprocess.run(cmd, cwd=clone, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if r.returncode != 0:
            print(r.stdout[-4000:], file=sys.stderr)
            sys.exit(f"readme.quickstart: step '{title}' failed (exit {r.returncode}):\n{code}")


def main():
    readme = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "README.md")
    build = os.path.abspath(os.environ.get("GEODESC_BUILD_DIR", os.path.join(ROOT, "build")))
    if not os.access(os.path.join(build, "geodesc"), os.X_OK):
        sys.exit(f"readme.quickstart: {build}/geodesc: no such program (build first)")
    found = steps(readme)
    if not found:
        sys.exit(f"{readme}: the quick start has no numbered steps")
    if not any(INSTALL in code for _, blocks, _ in found for _, code in blocks):
        sys.exit(f"{readme}: the quick start no longer installs with {INSTALL}")
    top, clone = scratch_clone(build)
    env = dict(os.environ, PYTHONPATH=os.path.join(build, "python"), PYTHONDONTWRITEBYTECODE="1")
    skipped = []
    try:
        for title, blocks, files in found:
            code = "".join(c for _, c in blocks)
            runs = [l for l in code.splitlines() if l.strip() and l.strip() != INSTALL]
            if not runs:
                print(f"readme.quickstart: step '{title}': {INSTALL} is what CI has just run; not repeated")
                continue
            if "../shared" in code and not os.path.isdir(os.path.join(top, "shared")):
                skipped.append(title)
                print(f"readme.quickstart: SKIPPED step '{title}': it reads ../shared, and this checkout "
                      f"has no {os.path.normpath(os.path.join(ROOT, '..', 'shared'))}")
                continue
            start = time.time()
            run_step(title, blocks, clone, env)
            missing = [f for f in files if not os.path.exists(os.path.join(clone, f))]
            if missing:
                sys.exit(f"readme.quickstart: step '{title}' did not write {', '.join(missing)}")
            print(f"readme.quickstart: step '{title}': {time.time() - start:.0f} s, wrote {', '.join(files)}")
    finally:
        shutil.rmtree(top, ignore_errors=True)
    return SKIPPED if skipped else 0


if __name__ == "__main__":
    sys.exit(main())
