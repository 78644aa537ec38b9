#!/usr/bin/env bash
# Times the first 40 000 steps of the LIGGGHTS anchor `drum.in` (20 000 settling, 20 000
# turning at 60 rpm) and the same drum in Arachis (`examples/scenarios/drum.ron` to 0.4 s), in
# one sitting, on one process / one thread. Prints each code's loop time.
# Needs `apt-get install liggghts` and python3 (the anchor's `mkdrum.py` writes the STL).
#   bench/drum_vs_liggghts.sh [ANCHOR_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
anchor=$(realpath "${1:-bench/liggghts}")
work=$(mktemp -d)
cargo build --release --quiet
. bench/liggghts/inputs.sh
drum40k_input "$anchor" "$work"
(cd "$work" && liggghts -in drum40k.in > log.drum)
awk '/^Loop time of/ {t += $4} END {printf "LIGGGHTS 1 process: %.2f s loop (40 000 steps)\n", t}' "$work/log.drum"
RAYON_NUM_THREADS=1 ./target/release/arachis run examples/scenarios/drum.ron --out "$work/a" \
  --set duration=0.4 --quiet 2>/dev/null | sed "s/^/Arachis 1 thread: /"
rm -rf "$work"
