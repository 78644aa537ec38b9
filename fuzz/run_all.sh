#!/usr/bin/env bash
# The bounded fuzz run: RUNS inputs per target (default 100 000), coverage-guided, from the
# seed corpus. Needs the nightly toolchain and `cargo install cargo-fuzz`.
#   bash fuzz/run_all.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")"
runs=${1:-100000}
[ -d corpus/scenario ] || bash seed_corpus.sh
for t in scenario machine materials sheller stl obj; do
  start=$(date +%s)
  cargo +nightly fuzz run -O -a "$t" "corpus/$t" -- -runs="$runs" -max_len=65536 \
    -rss_limit_mb=4096 -timeout=20 -print_final_stats=1 2>&1 \
    | grep -E "stat::number_of_executed_units|stat::peak_rss_mb|Done [0-9]+ runs|ERROR|panicked|SUMMARY" || true
  echo "$t: $(( $(date +%s) - start )) s"
done
