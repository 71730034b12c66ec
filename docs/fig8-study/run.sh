#!/bin/bash
# The Fig. 8 study of docs/evaluation.md ("Why the PSDF's band error is above TSDF's"): six train
# scenes of the paper-scale benchmark, simulated as bench-recon's simulate phase makes them (seed
# 7000 + scene number, all views, scale 1) into out/bench-recon/data. Needs `ninja study_band_observations`
# in build/release (or `make bench`). About 1.5 min and 0.4 GB of output per 88-view scene.
set -e
cd "$(dirname "$0")/../.."
S=build/release/bench/study_band_observations
for s in Zigzag/Scene_1 Chrome_screw/Scene_1 Gear/Scene_1 Eye_bolt/Scene_1 Tube_fitting/Scene_1 Zigzag/Scene_4; do
  d=out/study/${s/\//_}
  [ -f $d/header.json ] || $S out/bench-recon/data/$s $d --stride 4 --kappa 5 --sdf-distance incidence
done
python3 scripts/band_observation_study.py out/study/Zigzag_Scene_1 out/study/Chrome_screw_Scene_1 \
  out/study/Gear_Scene_1 out/study/Eye_bolt_Scene_1 out/study/Tube_fitting_Scene_1 out/study/Zigzag_Scene_4 --json docs/fig8-study/summary.json > docs/fig8-study/tables.md
