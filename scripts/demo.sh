#!/usr/bin/env bash
# The demo: a small bin scene with exact truth, fused with TSDF and TSDF w/ W_thr.
# Usage: scripts/demo.sh <binfuse binary> <output folder>
set -euo pipefail
bin=${1:-build/release/bin/binfuse}
out=${2:-out/demo}
mkdir -p "$out"
echo "== 1. scene: the built-in analytic bin (spheres and boxes), 12 views at 0.5 scale"
"$bin" analytic-scene --out "$out/data" --views 12 --scale 0.5 --overwrite
scene="$out/data/Analytic/Scene_1"
echo
echo "== 2. what the scene holds"
"$bin" info "$scene"
echo
echo "== 3. fusion (0.5 mm voxels, 1.5 mm truncation)"
"$bin" fuse "$scene" --method tsdf --voxel-mm 0.5 --truncation-mm 1.5 --out "$out/tsdf.ply"
"$bin" fuse "$scene" --method tsdf-wthr --voxel-mm 0.5 --truncation-mm 1.5 --out "$out/tsdf-wthr.ply"
echo
echo "demo done: meshes in $out/ (open them in any PLY viewer)"
