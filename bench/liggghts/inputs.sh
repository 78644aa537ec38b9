# Shared by the bench scripts (sourced): the LIGGGHTS inputs they derive from this directory's
# anchors, written into a work directory.

# settle.in as it is, and settle2.in for two MPI processes (a 2 × 1 × 1 processor grid).
settle_inputs() { # ANCHOR_DIR WORK_DIR
  cp "$1/settle.in" "$2/"
  sed 's/^units si$/units si\nprocessors 2 1 1/' "$1/settle.in" > "$2/settle2.in"
}

# drum40k.in: drum.in up to its first turning run, shortened to 20 000 steps (20 000 settling
# and 20 000 turning in all), with the drum's STL from mkdrum.py.
drum40k_input() { # ANCHOR_DIR WORK_DIR
  (cd "$2" && python3 "$1/mkdrum.py" > /dev/null)
  awk '/^run 80000/ {print "run 20000"; exit} {print}' "$1/drum.in" > "$2/drum40k.in"
}
