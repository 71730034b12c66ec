#!/bin/bash
# Issue 13: Eye_bolt's symmetry metadata (none -> discrete, the mesh is C2 about its shank): check
# that a fresh simulation writes the same scene.json but for that field, patch the three test
# scenes, rerun bench-detect (Table 2) and the NBV-12 detection; then evaluate the NBV-12 meshes.
set -u
B=/work/main/build/release/bin/binfuse
W=/work/main/out/bench-recon-paper7
N=/work/main/out/bench-nbv-paper7
T=/work/main/out/sym-check
if [ ! -f $T/done ]; then
  rm -rf $T; t0=$(date +%s)
  $B simulate --out $T --object Eye_bolt --bin low --first-scene 5 --scenes 1 --scale 1 --seed 7005 --overwrite > $T.log 2>&1 || exit 1
  touch $T/done; echo "SIM $(( $(date +%s)-t0 )) s"
fi
/usr/bin/python3 - <<'PY' || exit 2
import json
W='/work/main/out/bench-recon-paper7'
new=json.load(open('/work/main/out/sym-check/Eye_bolt/Scene_5/Sim/scene.json'))
old=json.load(open(W+'/data/Eye_bolt/Scene_5/Sim/scene.json'))
old2=json.loads(json.dumps(old)); old2['part']['symmetry']='discrete'; old2['part']['uses_add_s']=True
print('fresh simulation equals patched old scene.json:', new==old2)
if new!=old2:
    for k in new:
        if new[k]!=old2.get(k): print('differs', k)
    raise SystemExit(1)
for n in (2,3,5):
    p=f'{W}/data/Eye_bolt/Scene_{n}/Sim/scene.json'; j=json.load(open(p))
    j['part']['symmetry']='discrete'; j['part']['uses_add_s']=True
    open(p+'.tmp','w').write(json.dumps(j,indent=2)); import os; os.replace(p+'.tmp',p)
print('patched')
PY
cmp <(cd $T/Eye_bolt/Scene_5 && find . -type f ! -name scene.json | sort | xargs md5sum) <(cd $W/data/Eye_bolt/Scene_5 && find . -type f ! -name scene.json | sort | xargs md5sum) && echo "other files identical"
mkdir -p $W/detect-v2
t0=$(date +%s)
[ -f $W/detect-v2/table2.json ] || $B bench-detect --data $W/data --fused $W/fused --out-json $W/detect-v2/table2.json --poses-dir $W/detect-v2/poses --cache-dir /work/main/out/bench-detect/models > $W/detect-v2/log 2>&1 || exit 3
echo "DETECT $(( $(date +%s)-t0 )) s"
mkdir -p $N/detect-v2
[ -f $N/detect-v2/table2.json ] || $B bench-detect --data $W/data --fused $N/fused --inputs psdf --out-json $N/detect-v2/table2.json --poses-dir $N/detect-v2/poses --cache-dir /work/main/out/bench-detect/models > $N/detect-v2/log 2>&1 || exit 4
echo "NBV DETECT done"
mkdir -p $N/eval
for P in Zigzag Chrome_screw Gear Eye_bolt Tube_fitting DIN_connector DSub_connector; do
  for n in 2 3 5; do
    j=$N/eval/${P}_Scene_$n.json
    [ -f $j ] && continue
    $B eval $W/data/$P/Scene_$n --mesh $N/fused/$P/Scene_$n/psdf.ply --json $j > $N/eval/${P}_Scene_$n.log 2>&1 || { echo "EVAL FAIL $P $n"; exit 5; }
    echo "EVAL $P $n $(date +%T)"
  done
done
echo "ALL DONE $(date)"
