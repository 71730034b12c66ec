#!/usr/bin/python3
"""Which instances each fused input detects, against how much of each instance it reconstructed
(a study, not the protocol).

Joins bench-detect's --poses-dir files (<part>_Scene_<n>_<input>.json: top-k hypotheses labelled
with their true instance, and the true poses with their visibility) with `binfuse eval --mesh
tsdf.ply,tsdf-wthr.ply,psdf.ply --json` per scene (per-instance metrics: completeness and mean
distance of Object_k). An instance counts when visib_fract >= 0.5 in the top-centre view (the
protocol's k); it is found by an input when one of the input's top-k hypotheses is correct on it
(each instance once, as bench-detect counts). Used for docs/evaluation.md (issue 13 item 4: why
W_thr's surface detects more parts than PSDF's).

    /usr/bin/python3 scripts/detection_instance_breakdown.py out/bench-recon-paper7/detect/poses \
        out/instance-study [--a tsdf-wthr --b psdf]
"""
import argparse
import collections
import glob
import json
import os


def found_instances(poses):
    """Indices of the visible instances that the top-k hypotheses find.

    bench-detect labels each hypothesis with its nearest true instance among all of them (hidden
    ones included) and counts matches one-to-one over the visible ones; taking the correct
    hypotheses on visible instances in rank order, each instance once, gives the same count on
    every scene and input of the paper-scale run (checked against table2.json's matched counts)."""
    k = poses["instances"]["visible"]
    visible = [t["visible"] for t in poses["truth_poses"]]
    taken = set()
    for h in sorted(poses["hypotheses"], key=lambda h: h["rank"])[:k]:
        g = h.get("gt_instance")
        if h["correct"] and g is not None and visible[g] and g not in taken:
            taken.add(g)
    return taken


def mean(values):
    values = [v for v in values if v is not None]
    return sum(values) / len(values) if values else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("poses_dir")
    ap.add_argument("instance_dir")
    ap.add_argument("--a", default="tsdf-wthr")
    ap.add_argument("--b", default="psdf")
    args = ap.parse_args()
    inputs = (args.a, args.b)
    rows = []  # one per counted instance: scene, part, found[a], found[b], metrics[a], metrics[b]
    for path in sorted(glob.glob(os.path.join(args.instance_dir, "*_Scene_*.json"))):
        scene = os.path.basename(path)[: -len(".json")]
        metrics = json.load(open(path))["methods"]
        poses = {}
        for i in inputs:
            p = os.path.join(args.poses_dir, f"{scene}_{i}.json")
            if not os.path.exists(p) or i not in metrics:
                break
            poses[i] = json.load(open(p))
        if len(poses) < len(inputs):
            continue
        found = {i: found_instances(poses[i]) for i in inputs}
        per_object = {i: {m["object"]: m for m in metrics[i]["instances"]} for i in inputs}
        truth = poses[inputs[0]]["truth_poses"]
        for g, t in enumerate(truth):
            if not t["visible"]:
                continue
            rows.append({
                "scene": scene,
                "part": scene.rsplit("_Scene_", 1)[0],
                "found": {i: g in found[i] for i in inputs},
                "metrics": {i: per_object[i].get(t["name"], {}) for i in inputs},
            })
    a, b = inputs
    print(f"{len(rows)} counted instances in {len({r['scene'] for r in rows})} scenes\n")
    print(f"| found by | instances | {a} completeness % | {b} completeness % | {a} mean distance mm |"
          f" {b} mean distance mm | {a} outlier vertices | {b} outlier vertices |")
    print("|---|---|---|---|---|---|---|---|")
    groups = collections.OrderedDict()
    for key in ((True, True), (True, False), (False, True), (False, False)):
        groups[key] = [r for r in rows if (r["found"][a], r["found"][b]) == key]
    names = {(True, True): "both", (True, False): f"{a} only", (False, True): f"{b} only",
             (False, False): "neither"}
    for key, rs in groups.items():
        def col(i, field):
            return mean([r["metrics"][i].get(field) for r in rs])
        print(f"| {names[key]} | {len(rs)} | {col(a, 'completeness_pct'):.1f} | {col(b, 'completeness_pct'):.1f} |"
              f" {col(a, 'mean_distance_mm'):.3f} | {col(b, 'mean_distance_mm'):.3f} |"
              f" {col(a, 'outliers'):.0f} | {col(b, 'outliers'):.0f} |")
    print(f"\nDetection rate by the instance's own completeness (each input's own):\n")
    print(f"| completeness % | {a} instances | {a} found % | {b} instances | {b} found % |")
    print("|---|---|---|---|---|")
    edges = (0, 50, 70, 85, 95, 100.01)
    for lo, hi in zip(edges, edges[1:]):
        cells = []
        for i in inputs:
            # An instance without a completeness (no truth samples) is left out, as in the means.
            rs = [r for r in rows if r["metrics"][i].get("completeness_pct") is not None
                  and lo <= r["metrics"][i]["completeness_pct"] < hi]
            rate = 100.0 * sum(r["found"][i] for r in rs) / len(rs) if rs else float("nan")
            cells += [str(len(rs)), f"{rate:.1f}"]
        print(f"| {lo:g}-{min(hi, 100):g} | " + " | ".join(cells) + " |")
    print(f"\nPer part (found {a} / {b}; mean completeness {a} / {b}):\n")
    print(f"| part | instances | found {a} | found {b} | completeness {a} % | completeness {b} % |")
    print("|---|---|---|---|---|---|")
    for part in sorted({r["part"] for r in rows}):
        rs = [r for r in rows if r["part"] == part]
        print(f"| {part} | {len(rs)} | {sum(r['found'][a] for r in rs)} | {sum(r['found'][b] for r in rs)} |"
              f" {mean([r['metrics'][a].get('completeness_pct') for r in rs]):.1f} |"
              f" {mean([r['metrics'][b].get('completeness_pct') for r in rs]):.1f} |")


if __name__ == "__main__":
    main()
