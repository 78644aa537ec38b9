#!/usr/bin/env bash
# Every peer comparison of docs/performance.md in one sitting on this machine, printed as one
# Markdown table of whole-process wall times and ratios (peer time / Arachis time; above 1,
# Arachis is faster). Cases: LIGGGHTS's `settle` bed (1 and 2 processes against 1 and 2
# threads), LIGGGHTS's drum with rolling friction (first 40 000 steps), Yade's bonded block
# (5 000 steps), the 0.2 mm compression to 2 mm (against its one-minute target) and, with
# `--sheller`, the default sheller run (bench/sheller_default.sh, about half an hour).
# Needs `apt-get install liggghts yade` (and mpirun for LIGGGHTS's two processes).
#   bench/all.sh [--sheller]
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release --quiet
arachis=$root/target/release/arachis
. bench/liggghts/inputs.sh

# Whole-process wall time of a command, in seconds (its output kept in $work/last.log).
timed() {
  local t0 t1
  t0=$(date +%s.%N)
  if ! "$@" > "$work/last.log" 2>&1; then
    echo "failed: $*" >&2
    tail -n 20 "$work/last.log" >&2
    exit 1
  fi
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc -l | xargs printf "%.2f"
}
ratio() { echo "$1 / $2" | bc -l | xargs printf "%.2f"; }
rows=()
row() { rows+=("| $1 | $2 | $3 | $4 |"); }

# settle: LIGGGHTS 1 and 2 processes, Arachis 1 and 2 threads.
settle_inputs "$root/bench/liggghts" "$work"
l1=$(cd "$work" && timed liggghts -in settle.in)
l2=$(cd "$work" && timed mpirun --allow-run-as-root -np 2 liggghts -in settle2.in)
a1=$(RAYON_NUM_THREADS=1 timed "$arachis" run examples/scenarios/settle.ron --out "$work/s1" --quiet)
a2=$(RAYON_NUM_THREADS=2 timed "$arachis" run examples/scenarios/settle.ron --out "$work/s2" --quiet)
row "settle, 1 process / 1 thread" "LIGGGHTS $l1 s" "$a1 s" "$(ratio "$l1" "$a1") × (target 1.5 ×)"
row "settle, 2 threads against 1 process" "LIGGGHTS $l1 s" "$a2 s" "$(ratio "$l1" "$a2") × (target 3 ×)"
row "settle, 2 processes / 2 threads" "LIGGGHTS $l2 s" "$a2 s" "$(ratio "$l2" "$a2") ×"

# The drum with rolling friction: 20 000 settling and 20 000 turning steps.
drum40k_input "$root/bench/liggghts" "$work"
ld=$(cd "$work" && timed liggghts -in drum40k.in)
d1=$(RAYON_NUM_THREADS=1 timed "$arachis" run examples/scenarios/drum.ron --out "$work/d1" --set duration=0.4 --quiet)
d2=$(RAYON_NUM_THREADS=2 timed "$arachis" run examples/scenarios/drum.ron --out "$work/d2" --set duration=0.4 --quiet)
row "drum, 1 thread" "LIGGGHTS $ld s" "$d1 s" "$(ratio "$ld" "$d1") × (target 1.5 ×)"
row "drum, 2 threads" "LIGGGHTS $ld s" "$d2 s" "$(ratio "$ld" "$d2") × (target 2.5 ×)"

# Yade's bonded block.
cp bench/yade/bonded_block.py "$work/"
y1=$(cd "$work" && OMP_NUM_THREADS=1 timed yade -n -j 1 -x bonded_block.py)
b1=$(RAYON_NUM_THREADS=1 timed "$arachis" bench bonds --bonds 22800 --steps 5000)
b2=$(RAYON_NUM_THREADS=2 timed "$arachis" bench bonds --bonds 22800 --steps 5000)
row "Yade's bonded block, 1 thread" "Yade $y1 s" "$b1 s" "$(ratio "$y1" "$b1") × (target 10 ×)"
row "Yade's bonded block, 2 threads against 1" "Yade $y1 s" "$b2 s" "$(ratio "$y1" "$b2") ×"

# The 0.2 mm compression to 2 mm, two threads.
c2=$(timed "$arachis" compress examples/compression.ron --out "$work/c")
row "compression, 0.2 mm pod to 2 mm, 2 threads" "target 60 s" "$c2 s" "$(ratio 60 "$c2") × of the target"

if [ "${1:-}" = "--sheller" ]; then
  OUT="$work/sheller" bench/sheller_default.sh > "$work/sheller.txt"
  sh=$(sed -n 's/^whole process: \([0-9]*\) s.*/\1/p' "$work/sheller.txt")
  row "default sheller run, 2 threads" "–" "$sh s" "$(grep -o '[0-9.]* M particle-steps/s' "$work/sheller.txt" | head -1)"
fi

echo "Bench of $(git rev-parse --short HEAD), $(date -u +%Y-%m-%d), $(nproc) cores, whole processes:"
echo
echo "| case | peer | Arachis | ratio |"
echo "|---|---|---|---|"
printf '%s\n' "${rows[@]}"
