#!/usr/bin/env bash
# Ships the project's own frame networks (`--frames ours-orinet`, `ours-affnet`, `ours`): a
# `geodesc train-frames` run's best.pth (lowest held-out error) becomes models/frames/orinet.pth or
# affnet.pth in float16 (torch.HalfStorage; the frame stage widens it to float32), and the run's
# config and log are kept beside it (models/frames/<network>-run/) for the card (models/frames/README.md).
#   usage: scripts/ship_frame_networks.sh [--orientation RUN] [--shape RUN]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
out=models/frames
mkdir -p "$out"
ship() {  # ship RUN FILE
  local run=$1 file=$2 name=${2%.pth}
  [ -f "$run/best.pth" ] || { echo "ship_frame_networks: no $run/best.pth" >&2; exit 1; }
  /usr/bin/python3 - "$run/best.pth" "$out/$file.tmp" <<'PY'
import sys, torch
state = torch.load(sys.argv[1], map_location="cpu")
torch.save({k: v.half() for k, v in state.items()}, sys.argv[2], _use_new_zipfile_serialization=False)
PY
  mv "$out/$file.tmp" "$out/$file"
  mkdir -p "$out/$name-run"
  cp "$run/config.json" "$run/log.csv" "$out/$name-run/"
  echo "shipped $run/best.pth -> $out/$file ($(stat -c %s "$out/$file") bytes, sha256 $(sha256sum "$out/$file" | cut -c1-16))"
}
while [ $# -gt 0 ]; do
  case $1 in
    --orientation) ship "$2" orinet.pth; shift 2 ;;
    --shape) ship "$2" affnet.pth; shift 2 ;;
    *) echo "usage: $0 [--orientation RUN] [--shape RUN]" >&2; exit 2 ;;
  esac
done
