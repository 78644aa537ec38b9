#!/usr/bin/env bash
# Seeds fuzz/corpus/TARGET/ with the project's own files of each kind (cargo fuzz then grows
# the corpus by coverage). Mesh paths in the machine files are pointed at a small cube.
set -euo pipefail
cd "$(dirname "$0")"
root=..
mkdir -p corpus/{scenario,machine,materials,sheller,stl,obj}
cp $root/examples/scenarios/*.ron corpus/scenario/
cp $root/materials/*.ron corpus/materials/
cp $root/examples/sheller.ron corpus/sheller/
cp $root/meshes/at60/casing.stl $root/meshes/at60/cover.stl corpus/stl/
cube="$(pwd)/corpus/cube.stl"
cp $root/meshes/at60/casing.stl "$cube"
for m in $root/machines/*.ron; do
  sed -E "s#\"\.\./meshes/[^\"]*\.stl\"#\"$cube\"#g" "$m" > "corpus/machine/$(basename "$m")"
done
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n' > corpus/obj/tetra.obj
echo "seeded: $(ls corpus/* | wc -l) files"
