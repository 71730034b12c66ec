#!/usr/bin/env bash
# Issue 13 item 4: per-instance accuracy and completeness of the test split's fused meshes
# (out/bench-recon-paper7/fused: the projective run and its gate) against one truth per scene. MESHES picks the
# methods (default tsdf,tsdf-wthr,psdf; the ablations: MESHES=psdf-const-pi,psdf-const-tau).
# Resumes: a scene whose JSON exists is skipped (written atomically).
# Usage: BINFUSE=out/binfuse-<commit> bash docs/instance-study/run.sh [work]
set -euo pipefail
BIN=${BINFUSE:-build/release/bin/binfuse}
WORK=${1:-out/bench-recon-paper7}
OUT=${OUT:-out/instance-study}
MESHES=${MESHES:-tsdf,tsdf-wthr,psdf}
mkdir -p "$OUT"
for dir in "$WORK"/fused/*/Scene_*; do
  part=$(basename "$(dirname "$dir")"); n=${dir##*_}
  json="$OUT/${part}_Scene_${n}.json"
  [ -f "$json" ] && continue
  t0=$(date +%s)
  list=$(echo "$MESHES" | tr ',' '\n' | sed "s|^|$dir/|; s|$|.ply|" | paste -sd,)
  "$BIN" eval "$WORK/data/$part/Scene_$n" --mesh "$list" \
    --json "$json" > "$OUT/${part}_Scene_${n}.log" 2>&1
  echo "${part}_Scene_${n} $(( $(date +%s) - t0 )) s" >> "$OUT/times.txt"
done
echo done >> "$OUT/times.txt"
