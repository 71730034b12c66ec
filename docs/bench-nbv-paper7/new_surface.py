#!/usr/bin/python3
"""Issue 15: how much new part surface each added view measures, per order (bench-nbv's per-scene files).

A pixel measures the parts when the renderer's mask says it sees a part and its raw depth lies within
1 mm of the exact depth (the oracle's tolerance); its point (from the exact depth) falls in a 1 mm
voxel of the world. For each order, the new part voxels of the view at position i are those no
earlier view of that order measured. Reads the raw depth, the exact depth (Sim/Exact_Depth) and the
mask (Sim/Mask) through the binfuse Python module (the latter two through a scene folder whose
Ensenso/Depth links to them).
Usage: PYTHONPATH=build/release/python new_surface.py <bench-nbv work folder> <ROBI data root> <tmp> [bin]
"""
import glob, json, os, shutil, sys
import numpy as np
import binfuse

work, data, tmp = sys.argv[1], sys.argv[2], sys.argv[3]
only_bin = sys.argv[4] if len(sys.argv) > 4 else 'full'
ranges = ((1, 4), (4, 12), (12, 20), (20, 30))


def linked_scene(scene_dir, images, name):
    """A copy of the scene folder whose Ensenso/Depth PNGs are `images`' (the same names)."""
    root = os.path.join(tmp, name)
    shutil.rmtree(root, ignore_errors=True)
    os.makedirs(os.path.join(root, 'Ensenso', 'Depth'))
    for e in os.listdir(scene_dir):
        if e != 'Ensenso':
            os.symlink(os.path.join(scene_dir, e), os.path.join(root, e))
    for e in os.listdir(os.path.join(scene_dir, 'Ensenso')):
        if e != 'Depth':
            os.symlink(os.path.join(scene_dir, 'Ensenso', e), os.path.join(root, 'Ensenso', e))
    for f in os.listdir(os.path.join(scene_dir, 'Ensenso', 'Depth')):
        src = os.path.join(images, f) if f.endswith('.png') else os.path.join(scene_dir, 'Ensenso', 'Depth', f)
        os.symlink(src, os.path.join(root, 'Ensenso', 'Depth', f))
    return binfuse.read_robi_scene(root)


rows = {}
for f in sorted(glob.glob(f'{work}/*.json')):
    d = json.load(open(f))
    if d['bin'] != only_bin:
        continue
    sd = os.path.abspath(os.path.join(data, d['scene']))
    raw = binfuse.read_robi_scene(sd)
    exact = linked_scene(sd, os.path.join(sd, 'Sim', 'Exact_Depth'), 'exact')
    mask_dir = os.path.join(tmp, 'mask_png')
    shutil.rmtree(mask_dir, ignore_errors=True)
    os.makedirs(mask_dir)
    for m in os.listdir(os.path.join(sd, 'Sim', 'Mask')):  # MASK_view_k.png -> DEPTH_view_k.png
        os.symlink(os.path.join(sd, 'Sim', 'Mask', m), os.path.join(mask_dir, m.replace('MASK_', 'DEPTH_')))
    mask = linked_scene(sd, mask_dir, 'mask')
    cam = raw.camera
    u, v = np.meshgrid(np.arange(cam.width), np.arange(cam.height))
    names = raw.view_names
    keys = {}
    for i, n in enumerate(names):
        r, e, m = raw.load_depth(i), exact.load_depth(i), mask.load_depth(i)
        good = (m > 0) & (r > 0) & (e > 0) & (np.abs(r - e) < 1.0)
        z = e[good].astype(np.float64)
        p = np.stack([(u[good] - cam.cx) / cam.fx * z, (v[good] - cam.cy) / cam.fy * z, z, np.ones_like(z)])
        w = (raw.pose(i) @ p)[:3]
        k = np.floor(w).astype(np.int64) + 4096
        keys[i] = set(np.unique((k[0] << 26) | (k[1] << 13) | k[2]).tolist())
    for c in d['curves']:
        seen = set(keys[c['order'][0]])
        for i, view in enumerate(c['order']):
            if i == 0:
                continue
            new = len(keys[view] - seen)
            seen |= keys[view]
            for lo, hi in ranges:
                if lo <= i < hi:
                    rows.setdefault((lo, hi, c['strategy']), []).append((new, len(keys[view])))
    print(f'# {d["scene"]} done', file=sys.stderr, flush=True)
print(f'| {only_bin} bins, views | strategy | new part voxels per view | part voxels measured per view | new share | n |')
print('|---|---|---|---|---|---|')
for (lo, hi, s), r in sorted(rows.items()):
    a = np.array(r, dtype=float)
    print(f'| {lo + 1}-{hi} | {s} | {a[:, 0].mean():.0f} | {a[:, 1].mean():.0f} | {a[:, 0].sum() / a[:, 1].sum():.3f} | {len(a)} |')
