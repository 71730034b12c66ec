#!/usr/bin/python3
"""Detections of a part counted with ADD over a symmetry group (a study, not the protocol).

Reads bench-detect's --poses-dir files (<part>_Scene_<n>_<input>.json: the top-k hypotheses and the
true poses) and the part's binary STL, and matches, per scene and input, the top-k hypotheses
greedily one-to-one to the instances with visib_fract >= 0.5, as SPEC §10.2 does, with the error
min over g in G of ADD(H g, T) (the mean distance of the model's vertices under H g and under T),
correct below 0.1 d. G: --symmetry none {I} (plain ADD: reproduces bench-detect's counts, the
check of this script), c2 {I, half turn about the part's z axis}, continuous {turns about z in
1-degree steps}. Prints matched / instances per input. Used for docs/evaluation.md (issue 13): DIN_connector,
whose only asymmetry (its pins) is below the detector's sampling, fails ADD with hypotheses that sit
on a true instance. (Eye_bolt was studied here too; its twin is exactly two-fold symmetric and is
now labelled so, so bench-detect counts it with ADD-S.)

    /usr/bin/python3 scripts/detection_symmetry_check.py out/bench-recon/detect/poses DIN_connector --symmetry continuous
"""
import argparse
import glob
import json
import os

import numpy as np


def stl_vertices(path):
    """The distinct vertices of a binary STL (80-byte header, count, 50 bytes a triangle)."""
    raw = open(path, "rb").read()
    n = int(np.frombuffer(raw, dtype="<u4", count=1, offset=80)[0])
    tri = np.frombuffer(raw, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]), count=n, offset=84)
    return np.unique(tri["v"].reshape(-1, 3).astype(np.float64), axis=0)


def group(symmetry):
    if symmetry == "none":
        steps = [0.0]
    elif symmetry == "c2":
        steps = [0.0, np.pi]
    else:
        steps = np.radians(np.arange(0.0, 360.0, 1.0))
    out = []
    for a in steps:
        g = np.eye(4)
        g[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
        out.append(g)
    return out


def error(h, t, points, g_set):
    truth = points @ t[:3, :3].T + t[:3, 3]
    return min(float(np.mean(np.linalg.norm(points @ (h @ g)[:3, :3].T + (h @ g)[:3, 3] - truth, axis=1)))
               for g in g_set)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("poses_dir")
    p.add_argument("part")
    p.add_argument("--symmetry", choices=["none", "c2", "continuous"], required=True)
    p.add_argument("--model", help="the part's STL (default: from the pose files)")
    a = p.parse_args()
    files = sorted(glob.glob(os.path.join(a.poses_dir, a.part + "_Scene_*_*.json")))
    if not files:
        raise SystemExit(f"error: no {a.part}_Scene_*_*.json in {a.poses_dir} (run bench-detect with --poses-dir)")
    tally, points, g_set = {}, None, group(a.symmetry)
    for f in files:
        d = json.load(open(f))
        if points is None:
            points = stl_vertices(a.model or d["model"])
        truth = [np.array(t["T_world_object"]).reshape(4, 4) for t in d["truth_poses"] if t["visib_fract"] >= 0.5]
        used, matched = set(), 0
        for hyp in d["hypotheses"][: len(truth)]:
            h = np.array(hyp["T_world_object"]).reshape(4, 4)
            for i, t in enumerate(truth):
                if i not in used and error(h, t, points, g_set) < 0.1 * d["diameter_mm"]:
                    used.add(i)
                    matched += 1
                    break
        m = tally.setdefault(d["input"], [0, 0])
        m[0] += matched
        m[1] += len(truth)
    for inp, (m, n) in sorted(tally.items()):
        print(f"{a.part} {inp}: {m}/{n} ({100.0 * m / n:.1f} %)")


if __name__ == "__main__":
    main()
