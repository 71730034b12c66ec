#!/usr/bin/python3
"""Where the top-k hypotheses of each input go (a study, not the protocol).

Reads bench-detect's --poses-dir files (<part>_Scene_<n>_<input>.json: the top-k hypotheses with
bench-detect's labels, and the true poses with their visibility) and sorts each scene's top-k
hypotheses (k = the instances with visib_fract >= 0.5 in the chosen view) into: correct on a
visible instance (each instance once: bench-detect's count, the check of this script), correct on
a hidden instance (visib_fract < 0.5), a second correct hypothesis on a taken instance, and wrong,
the wrong ones by their error against the nearest true instance (the protocol's error, ADD or
ADD-S, in part diameters d; correct is below 0.1 d). Totals over every scene, per input. Used for
docs/evaluation.md (issue 13: why W_thr's surface detects better than PSDF's).

    /usr/bin/python3 scripts/detection_topk_breakdown.py out/bench-recon-paper7/detect/poses
"""
import argparse
import collections
import glob
import json
import os

INPUTS = ("single-view", "tsdf", "tsdf-wthr", "psdf", "gt-mesh")


def error_bucket(error_mm, diameter_mm):
    if error_mm is None:
        return "wrong, no instance"
    for low, high in (("0.1", 0.25), ("0.25", 0.5), ("0.5", 1.0)):
        if error_mm < high * diameter_mm:
            return f"wrong, {low}-{high:g} d"
    return "wrong, >= 1 d"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("poses_dir")
    args = ap.parse_args()
    totals = collections.OrderedDict((i, collections.Counter()) for i in INPUTS)
    for path in sorted(glob.glob(os.path.join(args.poses_dir, "*.json"))):
        j = json.load(open(path))
        if j["input"] not in totals:
            continue
        c = totals[j["input"]]
        k = j["instances"]["visible"]
        visible = [t["visible"] for t in j["truth_poses"]]
        taken = set()
        c["k"] += k
        for h in sorted(j["hypotheses"], key=lambda h: h["rank"])[:k]:
            g = h.get("gt_instance")
            if h["correct"] and g is not None:
                if not visible[g]:
                    c["correct, hidden instance"] += 1
                elif g in taken:
                    c["correct, instance taken"] += 1
                else:
                    c["correct"] += 1
                    taken.add(g)
            else:
                c[error_bucket(h.get("error_mm"), j["diameter_mm"])] += 1
    columns = sorted({key for c in totals.values() for key in c if key != "k"})
    print("| input | k | " + " | ".join(columns) + " |")
    print("|---" * (len(columns) + 2) + "|")
    for name, c in totals.items():
        if c["k"]:
            print(f"| {name} | {c['k']} | " + " | ".join(str(c[col]) for col in columns) + " |")


if __name__ == "__main__":
    main()
