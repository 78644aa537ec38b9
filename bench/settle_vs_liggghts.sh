#!/usr/bin/env bash
# Times the LIGGGHTS anchor `settle.in` and the same bed in Arachis, in one sitting, on this
# machine: LIGGGHTS on 1 and 2 MPI processes, Arachis on 1 and 2 threads. Prints particle-steps
# per second for each (LIGGGHTS: atoms × steps / loop time; Arachis: its own report).
# Needs `apt-get install liggghts` (and mpirun for the 2-process run).
#   bench/settle_vs_liggghts.sh [ANCHOR_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
anchor=${1:-bench/liggghts}
work=$(mktemp -d)
cargo build --release --quiet
. bench/liggghts/inputs.sh
settle_inputs "$(realpath "$anchor")" "$work"
lig() { # input, procs
  if [ "$2" = 1 ]; then (cd "$work" && liggghts -in "$1" > "log.$1.$2"); else
    (cd "$work" && mpirun --allow-run-as-root -np 2 liggghts -in "$1" > "log.$1.$2"); fi
  awk -v p="$2" '/^Loop time of/ {printf "LIGGGHTS procs=%d loop=%.2f s  %.2f M particle-steps/s\n", p, $4, $12*$9/$4/1e6}' "$work/log.$1.$2"
}
lig settle.in 1
lig settle2.in 2 || echo "LIGGGHTS procs=2: mpirun failed"
for t in 1 2; do
  RAYON_NUM_THREADS=$t ./target/release/arachis run examples/scenarios/settle.ron --out "$work/a$t" --quiet 2>/dev/null \
    | sed "s/^/Arachis threads=$t: /"
done
rm -rf "$work"
