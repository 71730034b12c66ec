#!/bin/bash
# Simulates test scenes of the seven-part paper-scale benchmark (docs/bench-recon-paper7) one by one,
# exactly as bench-recon's simulate phase does (seed 7000 + n; Scene_2, Scene_3 full bins, Scene_5 a
# low bin; 1280 x 1024, every dome view). Arguments: <Part>/Scene_<n> ...; default: all 21 test scenes.
# Used to resume bench-nbv on a new machine with only the scenes whose curves are not yet measured.
set -e
B=${BINFUSE:-/work/main/build/release/bin/binfuse}
D=/work/main/out/bench-recon-paper7/data
scenes=("$@")
if [ ${#scenes[@]} -eq 0 ]; then
  for p in Zigzag Chrome_screw Gear Eye_bolt Tube_fitting DIN_connector DSub_connector; do
    for n in 2 3 5; do scenes+=("$p/Scene_$n"); done
  done
fi
for s in "${scenes[@]}"; do
  p=${s%%/*}; n=${s##*_}
  bin=full; [ "$n" -ge 4 ] && bin=low
  t0=$(date +%s)
  $B simulate --out $D --object "$p" --bin $bin --first-scene "$n" --scenes 1 --scale 1 --seed $((7000 + n)) --overwrite > /dev/null
  echo "simulated $s ($bin bin) in $(( $(date +%s) - t0 )) s"
done
