#!/usr/bin/python3
"""Issue 15: what the chosen views look at, per strategy and bin type, from bench-nbv's per-scene files.

For the views at positions [lo, hi) of each order (position 0 is the shared start view):
  part px   the parts' visible pixels in the view (Sim/visibility.json, the renderer's truth)
  tilt      the angle between the camera's optical axis and straight down, degrees
  nearest   the angle at the bin centre between the view and the nearest view chosen before it, degrees
Usage: view_stats.py <bench-nbv work folder> <ROBI data root>
"""
import glob, json, math, sys
import numpy as np

work, data = sys.argv[1], sys.argv[2]
ranges = ((1, 4), (4, 12), (12, 20), (20, 30))
rows = {}
for f in sorted(glob.glob(f'{work}/*.json')):
    d = json.load(open(f))
    scene = d['scene']
    vis = json.load(open(f'{data}/{scene}/Sim/visibility.json'))
    # The orders are indices into the scene's views (Ensenso/list.txt); this reads views by name.
    listed = [l.split()[0] for l in open(f'{data}/{scene}/Ensenso/list.txt') if l.strip()]
    assert listed == [f'view_{i}' for i in range(len(listed))], f'{scene}: list.txt is not view_0..view_N-1 in order'
    part_px = {int(k.split('_')[1]): sum(o['visible_px'] for o in v.values()) for k, v in vis.items()}
    pose = {}
    for j in glob.glob(f'{data}/{scene}/GT_Depth_Raw/DEPTH_view_*.json'):
        view = int(j.rsplit('_', 1)[1].split('.')[0])
        pose[view] = np.array(json.load(open(j))['cam_pose']).reshape(4, 4)  # camera to world
    def direction(v):
        c = pose[v][:3, 3]
        return c / np.linalg.norm(c)
    for c in d['curves']:
        order = c['order']
        for i, v in enumerate(order):
            if i == 0:
                continue
            tilt = math.degrees(math.acos(-pose[v][2, 2]))
            nearest = min(math.degrees(math.acos(np.clip(direction(v) @ direction(u), -1, 1))) for u in order[:i])
            for lo, hi in ranges:
                if lo <= i < hi:
                    rows.setdefault((d['bin'], lo, hi, c['strategy']), []).append((part_px[v], tilt, nearest))
print('| bin | views | strategy | part px per view | tilt deg | nearest chosen deg | n |')
print('|---|---|---|---|---|---|---|')
for (b, lo, hi, s), r in sorted(rows.items()):
    a = np.array(r)
    print(f'| {b} | {lo + 1}-{hi} | {s} | {a[:, 0].mean():.0f} | {a[:, 1].mean():.1f} | {a[:, 2].mean():.1f} | {len(a)} |')
