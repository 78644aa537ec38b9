#!/bin/sh
# The default sheller run as a benchmark (not a timed test): builds the release example, runs
# `cargo run --release --example sheller` as a user would (extra arguments pass through, e.g.
# `--preview`), and prints the whole-process wall time beside the run's own figures (machine
# time, steps, particle-steps per second, what ended it).
#   bench/sheller_default.sh [--preview] [--set path=value ...]
set -eu
cd "$(dirname "$0")/.."
out=${OUT:-out/bench_sheller}
cargo build --release --example sheller
rm -rf "$out"
start=$(date +%s)
./target/release/examples/sheller --quiet --out "$out" "$@" > "$out.log" 2>&1
end=$(date +%s)
grep -E "^AT60 sheller|^pods:|^step check|^step control" "$out.log"
echo "whole process: $((end - start)) s on $(nproc) cores ($(date -u +%Y-%m-%d))"
