#!/usr/bin/env bash
# The contact suite side by side with LIGGGHTS 3.8 on the same inputs: sphere-plane and
# sphere-sphere impacts over angles and restitutions, type A rolling on a plane and, with
# --drum, the anchor drum bed over a grid of restitution, friction, rolling friction and speed
# (about an hour on one core per code). Prints markdown tables (docs/validation.md keeps them).
# Needs `apt-get install liggghts` and python3.
#   bench/contacts_vs_liggghts.sh [--drum | --only-drum] [--anchor DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --example contact_suite --bin arachis
exec python3 bench/contacts_vs_liggghts.py "$@"
