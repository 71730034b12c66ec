#!/usr/bin/env bash
# The demo: a small simulated full bin of shiny parts (the digital twin of the ROBI capture), fused
# with TSDF, TSDF w/ W_thr and the paper's PSDF, evaluated, the parts' poses detected, and an HTML
# report of it all.
# Usage: scripts/demo.sh <binfuse binary> <output folder>
set -euo pipefail
bin=${1:-build/release/bin/binfuse}
out=${2:-out/demo}
mkdir -p "$out"
echo "== 1. simulate a full bin of polished-steel gears: 12 views of the ROBI dome at 0.5 scale"
"$bin" simulate --out "$out/data" --object Gear --bin full --views 12 --scale 0.5 --seed 1 --overwrite
scene="$out/data/Gear/Scene_1"
echo
echo "== 2. what the scene holds"
"$bin" info "$scene"
echo
# 1 mm voxels suit the 0.5-scale images (a pixel covers about 0.8 mm at 450 mm).
grid="--voxel-mm 1 --truncation-mm 3"
echo "== 3. fusion with the paper's PSDF (built-in inlier model, geometric sigma), mesh coloured by inlier probability"
"$bin" fuse "$scene" --method psdf $grid --out "$out/psdf.ply" --colour-by inlier_probability
echo
echo "== 4. TSDF, TSDF w/ W_thr and PSDF fused and evaluated against the exact truth (Table 1 of the paper)"
"$bin" eval "$scene" --methods tsdf,tsdf-wthr,psdf $grid --mesh-dir "$out" --convergence-every 4 --json "$out/eval.json"
echo
echo "== 5. 6D poses of the gears (PPF + ICP, SPEC §10) in the PSDF and TSDF meshes, checked against the truth"
model="$out/data/Object_models/Gear.stl"
mkdir -p "$out/detect/poses"
# The search is cut to the full bin's interior (Sim/scene.json: bin_inner_mm 280 x 190 x 90) less
# 1.5 mm off the floor and walls, up to one part diameter above the rim, as bench-detect does.
crop="-138.5,-93.5,1.5,138.5,93.5,135"
for method in psdf tsdf; do
  "$bin" detect --model "$model" --model-cache "$out/detect/Gear.ppf" --scene "$out/$method.ply" --truth "$scene" \
      --crop="$crop" --top 16 --out "$out/detect/poses/Gear_Scene_1_$method.json"
done
echo
echo "== 6. the HTML report: tables beside the paper, pictures of the top view, 3D viewer of the meshes and poses"
"$bin" report "$out" --out "$out/report.html"
echo
echo "demo done: the scene is in $scene, the meshes in $out/ (tsdf.ply, tsdf-wthr.ply, psdf.ply with sigma and"
echo "inlier_probability per vertex, psdf_inlier_probability.ply coloured for viewers), the table in $out/eval.json,"
echo "the poses in $out/detect/poses/, and everything together in $out/report.html (open it in a browser)"
