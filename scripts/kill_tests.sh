#!/usr/bin/env bash
# Kill tests (docs/RELIABILITY.md): geodesc prepare, train, colmap-export and extract --shard
# are killed with SIGKILL at random points, RUNS times each; after every kill
#   - nothing corrupt or partial is visible under a final name (every output
#     that exists equals the uninterrupted run's, or is a complete checkpoint),
#   - the same command run again (train: with --resume) completes,
#   - its outputs are identical to an uninterrupted run's: bit-identical
#     database contents, dataset files and model weights at the same step.
# Inputs are made by the project itself (the synthetic room-corner scene).
#
#   scripts/kill_tests.sh [RUNS] [WORK_DIR]      (default 10, a fresh /tmp dir)
#   KILL_COMMANDS="export shard prepare train train-moved" selects the commands
#   (train-moved: a killed run saved and restored by scripts/training_state.sh).
#
# The whole process group is killed (SIGKILL to -PGID), as a job scheduler or a
# terminal closing would: COLMAP child processes die with geodesc. Writes a
# Markdown table to WORK_DIR/kill_results.md; exit status 1 if any run failed.
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
runs=${1:-10}
work=${2:-$(mktemp -d /tmp/geodesc-kill.XXXXXX)}
mkdir -p "$work"
cli=$root/build/geodesc
scene_tool=$root/build/tests/make_synthetic_scene
[ -x "$cli" ] && [ -x "$scene_tool" ] || { echo "build first (build/geodesc, build/tests/make_synthetic_scene)" >&2; exit 1; }
commands=${KILL_COMMANDS:-export shard prepare train train-moved}
RANDOM=${KILL_SEED:-20261213}
results=$work/kill_results.md
failures=0
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}

log() { echo "[kill] $*" >&2; }

# Runs "$@" in its own process group; kills the group after $delay seconds
# unless it finished first. Prints "killed" or "finished:<rc>".
run_killed() {
  local delay=$1; shift
  local start deadline
  start=$(date +%s%N)
  deadline=$(awk -v s="$start" -v d="$delay" 'BEGIN { printf "%.0f", s + d * 1e9 }')
  setsid "$@" >"$work/last.out" 2>&1 &
  local pid=$!
  while kill -0 "$pid" 2>/dev/null; do
    if [ "$(date +%s%N)" -ge "$deadline" ]; then
      kill -KILL -- "-$pid" 2>/dev/null
      wait "$pid" 2>/dev/null
      echo killed
      return
    fi
    sleep 0.02
  done
  wait "$pid"
  echo "finished:$?"
}

elapsed() {  # seconds since $1 (date +%s%N)
  awk -v s="$1" -v n="$(date +%s%N)" 'BEGIN { printf "%.1f", (n - s) / 1e9 }'
}

elapsed_of_ref() { cat "$work/train_ref.seconds"; }

random_delay() {  # uniform in (0, $1) seconds
  awk -v r="$RANDOM" -v m="$1" 'BEGIN { printf "%.2f", (r + 0.5) / 32768 * m }'
}

# Canonical dump of a COLMAP database: every row of every table, in key order.
db_dump() {
  python3 - "$1" <<'PY'
import hashlib, sqlite3, sys
con = sqlite3.connect("file:" + sys.argv[1] + "?mode=ro", uri=True)
h = hashlib.sha256()
for (t,) in con.execute("SELECT name FROM sqlite_master WHERE type='table' ORDER BY name"):
    for row in con.execute(f"SELECT * FROM {t} ORDER BY 1, 2"):
        h.update(repr((t, row)).encode())
print(h.hexdigest())
PY
}

# The tensor data of a .gdm (everything after the JSON header, whose card
# holds wall-clock timings).
gdm_weights() {
  python3 - "$1" <<'PY'
import hashlib, struct, sys
b = open(sys.argv[1], "rb").read()
(j,) = struct.unpack_from("<I", b, 12)
start = (16 + j + 63) // 64 * 64
print(hashlib.sha256(b[start:-8]).hexdigest())
PY
}

json_without_seconds() {
  python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); d.pop("seconds",None); print(json.dumps(d,sort_keys=True))' "$1"
}

echo "| command | run | killed after (s) | killed? | state seen after the kill | rerun | identical to uninterrupted |" >"$results"
echo "|---|---|---|---|---|---|---|" >>"$results"
row() { echo "| $* |" >>"$results"; }

# --- inputs --------------------------------------------------------------
scene=$work/scene
[ -d "$scene" ] || "$scene_tool" "$scene" 6 480 360
log "scene: $(ls "$scene" | wc -l) images in $scene"

# --- colmap-export ---------------------------------------------------------
kill_export() {
  local ref=$work/export_ref args
  mkdir -p "$ref"
  args=(colmap-export --descriptor sift --overwrite --images "$scene")
  local t0; t0=$(date +%s%N)
  "$cli" "${args[@]}" --database "$ref/db.db" >/dev/null 2>&1 || { log "reference export failed"; return 1; }
  local dur want pairs_want; dur=$(elapsed "$t0")
  want=$(db_dump "$ref/db.db"); pairs_want=$(sha256sum <"$ref/db.db.pairs.txt")
  log "export reference: ${dur}s"
  for i in $(seq 1 "$runs"); do
    local d=$work/export_$i delay state="nothing" ok=yes
    rm -rf "$d"; mkdir -p "$d"
    delay=$(random_delay "$dur")
    local what; what=$(run_killed "$delay" "$cli" "${args[@]}" --database "$d/db.db")
    if [ -f "$d/db.db" ]; then
      if [ "$(db_dump "$d/db.db")" = "$want" ]; then state="complete db.db"; else state="PARTIAL db.db"; ok=no; fi
    fi
    local temps; temps=$(ls -a "$d" | grep -c '\.tmp' || true)
    [ "$temps" -gt 0 ] && state="$state, $temps temp file(s)"
    "$cli" "${args[@]}" --database "$d/db.db" >"$d/rerun.log" 2>&1; local rc=$?
    local same=no
    if [ $rc = 0 ] && [ "$(db_dump "$d/db.db")" = "$want" ] && [ "$(sha256sum <"$d/db.db.pairs.txt")" = "$pairs_want" ]; then same=yes; fi
    [ "$same" = yes ] && [ "$ok" = yes ] || failures=$((failures + 1))
    row "colmap-export | $i | $delay | $what | $state | exit $rc | $same"
  done
}

# --- prepare ---------------------------------------------------------------
kill_prepare() {
  local ref=$work/prepare_ref args
  args=(prepare --images "$scene" --name synthetic --max-keypoints 2000)
  local t0; t0=$(date +%s%N)
  "$cli" "${args[@]}" --work "$ref" >"$work/prepare_ref.log" 2>&1 || { log "reference prepare failed (see $work/prepare_ref.log)"; return 1; }
  local dur; dur=$(elapsed "$t0")
  log "prepare reference: ${dur}s"
  # COLMAP's multi-threaded mapper is not reproducible run to run (two
  # uninterrupted runs sometimes agree and sometimes not), so bit-identity is
  # checked on the deterministic part: prepare --sparse with the reference's
  # model (everything after the mapper: projection, visibility, patches).
  cp -r "$ref/sparse/best" "$work/fixed_sparse"
  args+=(--sparse "$work/fixed_sparse")
  rm -rf "$ref"; t0=$(date +%s%N)
  "$cli" "${args[@]}" --work "$ref" >"$work/prepare_ref.log" 2>&1 || { log "reference prepare --sparse failed"; return 1; }
  dur=$(elapsed "$t0")
  prepare_mode="--sparse"
  local f
  for i in $(seq 1 "$runs"); do
    local d=$work/prepare_$i delay state="" ok=yes
    rm -rf "$d"
    delay=$(random_delay "$dur")
    local what; what=$(run_killed "$delay" "$cli" "${args[@]}" --work "$d")
    for f in index.bin patches.bin crops.bin match_sets.png visibility.png; do
      if [ -f "$d/dataset/$f" ]; then
        if cmp -s "$d/dataset/$f" "$ref/dataset/$f"; then state="$state $f"; else state="$state PARTIAL:$f"; ok=no; fi
      fi
    done
    if [ -f "$d/dataset/summary.json" ]; then
      state="$state summary.json"
      for f in index.bin patches.bin crops.bin match_sets.png visibility.png; do
        [ -f "$d/dataset/$f" ] || { state="$state (summary.json without $f)"; ok=no; }
      done
    fi
    [ -f "$d/database.db" ] && state="$state database.db"
    [ -d "$d/sparse" ] && state="$state sparse/"
    "$cli" "${args[@]}" --work "$d" >"$d.rerun.log" 2>&1; local rc=$?
    local same=yes
    for f in index.bin patches.bin crops.bin match_sets.png visibility.png; do cmp -s "$d/dataset/$f" "$ref/dataset/$f" || same=no; done
    [ "$(json_without_seconds "$d/dataset/summary.json" 2>/dev/null)" = "$(json_without_seconds "$ref/dataset/summary.json")" ] || same=no
    [ $rc = 0 ] || same=no
    [ "$same" = yes ] && [ "$ok" = yes ] || failures=$((failures + 1))
    row "prepare ($prepare_mode) | $i | $delay | $what | ${state:-nothing} | exit $rc | $same"
  done
}

# --- train -----------------------------------------------------------------
kill_train() {
  local data=$work/prepare_ref/dataset
  [ -f "$data/index.bin" ] || { kill_prepare_ref_only || return 1; }
  local steps=${KILL_TRAIN_STEPS:-30}
  cat >"$work/tiny.json" <<JSON
{"name": "kill-test", "match_sets": 4, "set_size": 8, "steps": $steps, "seed": 3,
 "validate_every": 10, "checkpoint_every_s": 0.5, "threads": 1, "validation_scenes": []}
JSON
  local args=(train --data "$data" --config "$work/tiny.json" --resume)
  local ref=$work/train_ref t0; t0=$(date +%s%N)
  rm -rf "$ref"
  "$cli" "${args[@]}" --out "$ref" >"$work/train_ref.log" 2>&1 || { log "reference training failed (see $work/train_ref.log)"; return 1; }
  local dur want; dur=$(elapsed "$t0")
  echo "$dur" >"$work/train_ref.seconds"
  want=$(gdm_weights "$ref/last.gdm")
  log "train reference: ${dur}s for $steps steps"
  for i in $(seq 1 "$runs"); do
    local d=$work/train_$i delay state="" ok=yes
    rm -rf "$d"
    delay=$(random_delay "$dur")
    local what; what=$(run_killed "$delay" "$cli" "${args[@]}" --out "$d")
    if [ -f "$d/last.gdm" ]; then
      if "$cli" info "$d/last.gdm" >/dev/null 2>&1; then
        state="last.gdm at step $(python3 -c 'import json,struct,sys; b=open(sys.argv[1],"rb").read(); j=struct.unpack_from("<I",b,12)[0]; print(json.loads(b[16:16+j])["card"]["steps"])' "$d/last.gdm")"
      else state="CORRUPT last.gdm"; ok=no; fi
    fi
    [ -f "$d/checkpoint.pt" ] && state="$state, checkpoint.pt"
    "$cli" "${args[@]}" --out "$d" >"$d.rerun.log" 2>&1; local rc=$?
    local same=no
    [ $rc = 0 ] && [ "$(gdm_weights "$d/last.gdm")" = "$want" ] && same=yes
    # The loss log holds each step once, with the uninterrupted run's values.
    if [ "$same" = yes ] && ! diff -q <(cut -d, -f1-5 "$d/log.csv") <(cut -d, -f1-5 "$ref/log.csv") >/dev/null; then
      same="no (log.csv differs)"
    fi
    [ "$same" = yes ] && [ "$ok" = yes ] || failures=$((failures + 1))
    row "train | $i | $delay | $what | ${state:-nothing} | exit $rc | $same"
  done
}

# A run moved to a new machine: killed, its state saved (scripts/training_state.sh),
# the run folder deleted, the state restored, resumed: the same weights as the
# uninterrupted run (every file the resume needs is in the saved state).
kill_train_moved() {
  local ref=$work/train_ref want
  [ -f "$ref/last.gdm" ] || { log "train moved: needs the train reference (KILL_COMMANDS=train first)"; return 1; }
  want=$(gdm_weights "$ref/last.gdm")
  local d=$work/moved/geodesc-moved delay what rc same=no
  rm -rf "$work/moved" "$work/moved-state"
  mkdir -p "$work/moved"
  delay=$(random_delay "$(elapsed_of_ref)")
  what=$(run_killed "$delay" "$cli" train --data "$work/prepare_ref/dataset" --config "$work/tiny.json" --resume --out "$d")
  export STATE_ROOT=$work/moved-state GEODESC_BIN=$cli
  local saved=nothing
  if [ -f "$d/checkpoint.pt" ]; then
    bash "$root/scripts/training_state.sh" save "$d" >"$work/moved.log" 2>&1 || { log "training_state.sh save failed"; return 1; }
    saved="saved at step $(cat "$STATE_ROOT/geodesc-moved/STEP")"
  fi
  rm -rf "$d"
  bash "$root/scripts/training_state.sh" restore "$d" >>"$work/moved.log" 2>&1 || { log "training_state.sh restore failed"; return 1; }
  unset STATE_ROOT GEODESC_BIN
  "$cli" train --data "$work/prepare_ref/dataset" --config "$work/tiny.json" --resume --out "$d" >"$d.rerun.log" 2>&1
  rc=$?
  [ $rc = 0 ] && [ "$(gdm_weights "$d/last.gdm")" = "$want" ] && same=yes
  [ "$same" = yes ] || failures=$((failures + 1))
  row "train, moved (saved, folder deleted, restored) | 1 | $delay | $what | $saved | exit $rc | $same"
}

# --- extract --shard ----------------------------------------------------------
# A killed shard leaves only complete, valid feature files; its re-run keeps
# them, extracts the rest, and every file equals the unsharded run's.
kill_shard() {
  local ref=$work/shard_ref args=(extract --images "$scene" --max-keypoints 3000 --threads 1)
  "$cli" "${args[@]}" --out "$ref" >/dev/null 2>&1 || { log "reference extraction failed"; return 1; }
  # Kills are drawn over the shard's own run time, model loading included.
  local t0; t0=$(date +%s%N)
  "$cli" "${args[@]}" --out "$work/shard_timed" --shard 0/2 >/dev/null 2>&1 || { log "shard run failed"; return 1; }
  local dur; dur=$(elapsed "$t0")
  log "shard reference: ${dur}s"
  for i in $(seq 1 "$runs"); do
    local d=$work/shard_$i delay state ok=yes
    rm -rf "$d"
    delay=$(random_delay "$dur")
    local what; what=$(run_killed "$delay" "$cli" "${args[@]}" --out "$d" --shard 0/2)
    local done_before=0 f
    for f in "$d"/*.gdf; do
      [ -e "$f" ] || continue
      done_before=$((done_before + 1))
      cmp -s "$f" "$ref/$(basename "$f")" || { ok=no; log "shard run $i: $f differs from the reference"; }
    done
    state="$done_before complete .gdf"
    "$cli" "${args[@]}" --out "$d" --shard 0/2 >"$d.rerun.log" 2>&1; local rc=$?
    local same=yes kept
    kept=$(grep -o '[0-9]* kept' "$d.rerun.log" | awk '{print $1}')
    [ "${kept:-0}" = "$done_before" ] || { same=no; log "shard run $i: kept ${kept:-0}, expected $done_before"; }
    for f in "$ref"/view_0[024].png.gdf; do cmp -s "$f" "$d/$(basename "$f")" || same=no; done
    [ "$(ls "$d"/*.gdf | wc -l)" = 3 ] || same=no
    [ $rc = 0 ] && [ "$same" = yes ] && [ "$ok" = yes ] || failures=$((failures + 1))
    row "extract --shard 0/2 | $i | $delay | $what | $state | exit $rc, kept ${kept:-0} | $same"
  done
}

kill_prepare_ref_only() {
  "$cli" prepare --images "$scene" --name synthetic --max-keypoints 2000 --work "$work/prepare_ref" \
    >"$work/prepare_ref.log" 2>&1 || { log "prepare for training data failed"; return 1; }
}

for c in $commands; do
  case $c in
    export) kill_export || failures=$((failures + 1)) ;;
    shard) kill_shard || failures=$((failures + 1)) ;;
    prepare) kill_prepare || failures=$((failures + 1)) ;;
    train) kill_train || failures=$((failures + 1)) ;;
    train-moved) kill_train_moved || failures=$((failures + 1)) ;;
    *) echo "unknown command $c" >&2; exit 2 ;;
  esac
done
cat "$results"
echo "kill tests: $failures failure(s); work dir $work"
[ "$failures" = 0 ]
