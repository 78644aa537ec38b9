#!/usr/bin/env bash
# End-to-end check of `arachis sweep --slurm` on a real single-node Slurm:
#   1. starts munged, slurmctld and slurmd here (bench/slurm/start_single_node.sh; root);
#   2. writes the job array and the collect job for a three-point sweep of tiny runs
#      (bench/slurm/tiny_sweep.ron) and submits them with the printed command;
#   3. runs the same sweep without Slurm;
#   4. compares the two sweep.csv files bit for bit, every column but wall_seconds, and every
#      point's CSV outputs (time series, part loads, pods, outcome) byte for byte;
#   5. fails point 1 on purpose (its directory blocked), checks that the collect job is held,
#      that rewriting the scripts gives an array of only the missing point, and that the retry
#      completes the sweep with the same table.
# Usage: bench/slurm_sweep.sh [WORKDIR]   (needs `apt-get install slurm-wlm`)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
work=${1:-/tmp/arachis-slurm-check}
rm -rf "$work" && mkdir -p "$work"
cargo build --release --quiet
bin="$root/target/release/arachis"
eval "$(bench/slurm/start_single_node.sh)"
echo "slurm: $(sinfo -h -o '%P %a %D %t' | head -1) (SLURM_CONF=$SLURM_CONF)"
sweep="$root/bench/slurm/tiny_sweep.ron"

wait_for() { # job ids…: waits until none is queued or running
  while squeue -h -j "$(IFS=,; echo "$*")" 2>/dev/null | grep -q .; do sleep 1; done
}
physics() { # a sweep.csv without its wall_seconds column
  python3 - "$1" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
k = rows[0].index("wall_seconds")
for r in rows:
    print(",".join(v for i, v in enumerate(r) if i != k))
PY
}

echo "== 1. the sweep as a Slurm job array"
"$bin" sweep "$sweep" --out "$work/slurm" --slurm --time 00:10:00 --cpus-per-task 1 | tee "$work/slurm.txt"
submit=$(grep -A1 '^submit with:' "$work/slurm.txt" | tail -1 | sed 's/^ *//')
ids=$(eval "$submit" | grep -o '[0-9]\+' | tr '\n' ' ')
echo "submitted jobs: $ids"
wait_for $ids
read -r _ last _ <<< "$ids"; state=$(scontrol show job "$last" 2>/dev/null | grep -o "JobState=[A-Z]*" || true)
[ -s "$work/slurm/sweep.csv" ] || { echo "FAIL: the collect job wrote no sweep.csv ($state)"; cat "$work"/slurm/slurm/logs/* >&2; exit 1; }
echo "== 2. the same sweep on this machine, without Slurm"
"$bin" sweep "$sweep" --out "$work/local" --quiet > /dev/null
echo "== 3. comparison"
physics "$work/slurm/sweep.csv" > "$work/slurm.csv"
physics "$work/local/sweep.csv" > "$work/local.csv"
cat "$work/slurm.csv"
if cmp -s "$work/slurm.csv" "$work/local.csv"; then
  echo "sweep.csv: same bits, $(($(wc -l < "$work/slurm.csv") - 1)) points, every column but wall_seconds"
else
  echo "FAIL: the Slurm and local tables differ"; diff "$work/slurm.csv" "$work/local.csv"; exit 1
fi
n=0
for f in "$work"/slurm/points/*/*.csv; do
  rel=${f#"$work"/slurm/}
  cmp -s "$f" "$work/local/$rel" || { echo "FAIL: $rel differs"; exit 1; }
  n=$((n + 1))
done
echo "every point's CSV outputs (series, parts, pods, outcome, bonds): same bits, $n files"

echo "== 4. a failed task, then a retry of only the missing point"
retry="$work/retry"
blocked="$retry/points/001_rpm400_seed1"
mkdir -p "$retry/points" && echo "in the way" > "$blocked"
"$bin" sweep "$sweep" --out "$retry" --slurm --time 00:10:00 --cpus-per-task 1 > "$work/retry1.txt"
ids=$(bash "$retry/slurm/submit.sh" | grep -o '[0-9]\+' | tr '\n' ' ')
read -r array collect _ <<< "$ids"
while squeue -h -j "$array" 2>/dev/null | grep -q .; do sleep 1; done
state=""
for _ in $(seq 1 60); do
  state=$(scontrol show job "$collect" 2>/dev/null | grep -o 'JobState=[A-Z]* Reason=[A-Za-z]*' || true)
  case "$state" in *DependencyNeverSatisfied*) break ;; esac
  sleep 1
done
echo "point 1 failed ($(grep -h '^error' "$retry"/slurm/logs/point_1.log)); collect job: $state"
case "$state" in *PENDING*DependencyNeverSatisfied*) ;; *) echo "FAIL: the collect job is not held"; exit 1 ;; esac
scancel "$collect"
[ ! -e "$retry/sweep.csv" ] || { echo "FAIL: collect ran after a failed task"; exit 1; }
rm "$blocked"
"$bin" sweep "$sweep" --out "$retry" --slurm --time 00:10:00 --cpus-per-task 1 | tee "$work/retry2.txt"
grep -q 'array 1 of the 3 points' "$work/retry2.txt" || { echo "FAIL: the retry array is not just point 1"; exit 1; }
ids=$(bash "$retry/slurm/submit.sh" | grep -o '[0-9]\+' | tr '\n' ' ')
wait_for $ids
physics "$retry/sweep.csv" > "$work/retry.csv"
cmp -s "$work/retry.csv" "$work/local.csv" || { echo "FAIL: the retried sweep differs"; diff "$work/retry.csv" "$work/local.csv"; exit 1; }
echo "retry: only point 1 resubmitted; the completed table has the same bits"
echo "PASS"
