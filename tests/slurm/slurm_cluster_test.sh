#!/usr/bin/env bash
# scripts/slurm on a real one-node Slurm cluster started here on localhost
# (munged + slurmctld + slurmd under a scratch directory, stopped at the end):
# submit.sh's chain of extraction array -> matching array -> merge + mapper
# must give the database that colmap-export writes in one process, and a
# re-submitted chain after a lost feature file redoes only that image.
# Exits 77 (ctest: skipped) with the reason when the daemons cannot run here.
#   usage: tests/slurm/slurm_cluster_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$(dirname "$0")/../.." && pwd)
bin=$build/geodesc
skip() { echo "SKIPPED: $*"; exit 77; }
for b in munged slurmctld slurmd sbatch squeue scontrol sinfo; do
  command -v "$b" >/dev/null || skip "$b is not installed (scripts/install-deps.sh installs slurmctld slurmd slurm-client munge)"
done
tmp=$(mktemp -d /tmp/geodesc-slurm.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  [ -f "$tmp/munge/pid" ] && kill "$(cat "$tmp/munge/pid")" 2>/dev/null || true
  sleep 1
  [ -n "${GEODESC_KEEP_TEST_DIRS:-}" ] || rm -rf "$tmp"
}
trap cleanup EXIT

# munge: its own key, socket and files, so nothing of the machine's is used.
mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool"
chmod 700 "$tmp/munge"
head -c 1024 /dev/urandom > "$tmp/munge/munge.key"
chmod 400 "$tmp/munge/munge.key"
munged --force --key-file="$tmp/munge/munge.key" --socket="$tmp/munge/socket" --pid-file="$tmp/munge/pid" \
  --log-file="$tmp/munge/log" --seed-file="$tmp/munge/seed" 2>"$tmp/munge/stderr" \
  || skip "munged did not start: $(tail -n 1 "$tmp/munge/stderr")"

port=$((20000 + $$ % 20000))
cat > "$tmp/slurm.conf" <<CONF
ClusterName=geodesc-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=$(id -un)
SlurmdUser=$(id -un)
AuthType=auth/munge
AuthInfo=socket=$tmp/munge/socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$tmp/slurm.conf
slurmctld -D -i -f "$SLURM_CONF" >"$tmp/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >"$tmp/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 60); do
  state=$(sinfo -h -N -o %T 2>/dev/null || true)
  [[ $state == idle* ]] && break
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null || skip "a Slurm daemon exited: $(tail -n 2 "$tmp"/slurm*.out "$tmp"/slurm*.log 2>/dev/null | tr '\n' ' ')"; done
  sleep 0.5
done
[[ ${state:-} == idle* ]] || skip "the node did not come up (state '${state:-none}'): $(tail -n 1 "$tmp/slurmd.log" 2>/dev/null)"
echo "slurm: one-node cluster up ($(sinfo -h -o '%P %D %C'))"

# Waits for a job (all its array tasks) to leave the queue; fails unless every task COMPLETED.
wait_job() {
  for _ in $(seq 600); do
    local queued
    queued=$(squeue -h -j "$1" -o %r 2>/dev/null)
    [ -z "$queued" ] && break
    # An earlier job of the chain failed: this one will never start.
    [[ $queued == *DependencyNeverSatisfied* ]] && { echo "job $1: an earlier job failed"; tail -n 5 "$tmp"/work/*.log; return 1; }
    sleep 0.5
  done
  local states
  states=$(scontrol -o show job "$1" | grep -o 'JobState=[A-Z_]*' | sort -u | tr '\n' ' ')
  [ "$states" = "JobState=COMPLETED " ] || { echo "job $1: $states"; tail -n 5 "$tmp"/work/*.log; return 1; }
}

"$build/tests/make_synthetic_scene" "$tmp/images" 6 320 240
flags="--max-keypoints 500"
run_chain() {
  local ids
  ids=$(GEODESC_BIN=$bin EXTRACT_FLAGS=$flags "$src/scripts/slurm/submit.sh" "$tmp/images" "$tmp/work" 3 2 exhaustive)
  echo "$ids"
  wait_job "$(echo "$ids" | awk '/^merge/ {print $2}')"
}
run_chain
[ -n "$(find "$tmp/work/sparse" -name points3D.bin)" ] || { echo "no sparse model from the merge job"; exit 1; }
# shellcheck disable=SC2086
"$bin" colmap-export --database "$tmp/single.db" --images "$tmp/images" $flags >/dev/null
python3 "$src/tests/support/compare_colmap_databases.py" "$tmp/single.db" "$tmp/work/database.db"

# A lost feature file: the re-submitted chain extracts that one image only.
rm "$tmp/work/features/view_04.png.gdf"
rm -rf "$tmp/work/sparse"
run_chain
kept=$(cat "$tmp"/work/extract-*.log | grep -o '[0-9]* kept' | awk '{s += $1} END {print s}')
[ "$kept" = 5 ] || { echo "expected 5 feature files kept on the re-run, found ${kept:-none}"; cat "$tmp"/work/extract-*.log; exit 1; }
python3 "$src/tests/support/compare_colmap_databases.py" "$tmp/single.db" "$tmp/work/database.db"
echo "slurm: sharded chain equals colmap-export; re-run redid 1 of 6 images"
