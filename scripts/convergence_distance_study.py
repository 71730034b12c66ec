#!/usr/bin/python3
"""The projective and the incidence-scaled SDF distance side by side (issue 13 item 5, a study).

Reads docs/convergence-incidence/run.sh's output (<scene>_<distance>.json from `binfuse eval
--methods tsdf,tsdf-wthr,psdf --convergence-every 8 --json`) and prints, per distance:
the Fig. 8 curves (band error after every 8 views, the mean over the scenes of a bin type, as
bench-recon's convergence table averages them) and the Table 1 totals pooled over the scenes
(counts summed: completeness = reached / samples, outliers = outliers / samples, mean distance
over all inliers). With --svg it also draws the curves (one panel per bin type).

    /usr/bin/python3 scripts/convergence_distance_study.py out/convergence-incidence [--svg docs/img/x.svg]
"""
import argparse
import collections
import glob
import json
import os

METHODS = ("tsdf", "tsdf-wthr", "psdf")
DISTANCES = ("projective", "incidence")
COLOURS = {"tsdf": "#1f77b4", "tsdf-wthr": "#2ca02c", "psdf": "#d62728"}


def load(folder):
    runs = collections.defaultdict(dict)  # scene -> distance -> json
    for path in sorted(glob.glob(os.path.join(folder, "*_*.json"))):
        name = os.path.basename(path)[: -len(".json")]
        scene, distance = name.rsplit("_", 1)
        if distance in DISTANCES:
            runs[scene][distance] = json.load(open(path))
    # Only scenes with both distances, so that both sides average the same scenes.
    return {s: d for s, d in runs.items() if all(x in d for x in DISTANCES)}


def curves(runs, distance, bin_type):
    acc = collections.defaultdict(lambda: collections.defaultdict(list))
    for d in runs.values():
        j = d[distance]
        if j["bin"] != bin_type:
            continue
        for m in METHODS:
            for p in j["methods"][m].get("convergence", []):
                if p["mean_abs_error_mm"] is not None:
                    acc[m][p["views"]].append(p["mean_abs_error_mm"])
    return {m: sorted((v, sum(e) / len(e)) for v, e in pts.items()) for m, pts in acc.items()}


def pooled(runs, distance, bin_type=None):
    out = {}
    for m in METHODS:
        s = collections.Counter()
        dist = 0.0
        for d in runs.values():
            j = d[distance]
            if bin_type and j["bin"] != bin_type:
                continue
            r = j["methods"][m]
            for k in ("truth_samples", "truth_samples_reached", "inliers", "outliers"):
                s[k] += r[k]
            if r["mean_distance_mm"] is not None:
                dist += r["mean_distance_mm"] * r["inliers"]
        if s["truth_samples"] == 0 or s["inliers"] == 0:
            out[m] = (float("nan"),) * 3  # no scene of this bin type (a partial run)
            continue
        out[m] = (dist / s["inliers"], 100.0 * s["outliers"] / s["truth_samples"],
                  100.0 * s["truth_samples_reached"] / s["truth_samples"])
    return out


def svg(runs, path):
    w, h, pad = 420, 300, 50
    panels = []
    for i, bin_type in enumerate(("full", "low")):
        c = {dist: curves(runs, dist, bin_type) for dist in DISTANCES}
        pts = [p for dc in c.values() for m in dc.values() for p in m]
        if not pts:
            continue
        vmax = max(p[0] for p in pts)
        emin, emax = 0.0, max(p[1] for p in pts) * 1.1
        x0 = i * w

        def X(v):
            return x0 + pad + (w - 1.5 * pad) * v / vmax

        def Y(e):
            return h - pad + (pad * 1.5 - h) * (e - emin) / (emax - emin)

        g = [f'<text x="{x0 + w / 2}" y="20" text-anchor="middle" font-size="14">{bin_type} bins</text>',
             f'<line x1="{X(0)}" y1="{Y(0)}" x2="{X(vmax)}" y2="{Y(0)}" stroke="black"/>',
             f'<line x1="{X(0)}" y1="{Y(0)}" x2="{X(0)}" y2="{Y(emax)}" stroke="black"/>',
             f'<text x="{x0 + w / 2}" y="{h - 12}" text-anchor="middle" font-size="12">views fused</text>',
             f'<text x="{x0 + 14}" y="{h / 2}" font-size="12" transform="rotate(-90 {x0 + 14} {h / 2})" '
             f'text-anchor="middle">band error (mm)</text>']
        for t in range(0, int(vmax) + 1, 16):
            g.append(f'<text x="{X(t)}" y="{Y(0) + 14}" text-anchor="middle" font-size="10">{t}</text>')
        step = 0.1
        e = 0.0
        while e <= emax:
            g.append(f'<text x="{X(0) - 4}" y="{Y(e) + 3}" text-anchor="end" font-size="10">{e:.1f}</text>')
            e += step
        for dist, dash in (("projective", ""), ("incidence", ' stroke-dasharray="5,3"')):
            for m in METHODS:
                if m not in c[dist]:
                    continue
                line = " ".join(f"{X(v):.1f},{Y(e):.1f}" for v, e in c[dist][m])
                g.append(f'<polyline fill="none" stroke="{COLOURS[m]}" stroke-width="1.8"{dash} points="{line}"/>')
        panels.append("\n".join(g))
    legend = []
    for k, m in enumerate(METHODS):
        legend.append(f'<line x1="{60 + 150 * k}" y1="{h + 15}" x2="{85 + 150 * k}" y2="{h + 15}" '
                      f'stroke="{COLOURS[m]}" stroke-width="2"/><text x="{90 + 150 * k}" y="{h + 19}" '
                      f'font-size="12">{m}</text>')
    legend.append(f'<text x="520" y="{h + 19}" font-size="12">solid: projective, dashed: incidence</text>')
    doc = (f'<svg xmlns="http://www.w3.org/2000/svg" width="{2 * w}" height="{h + 30}" '
           f'font-family="sans-serif"><rect width="100%" height="100%" fill="white"/>\n'
           + "\n".join(panels) + "\n" + "\n".join(legend) + "\n</svg>\n")
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(doc)
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder")
    ap.add_argument("--svg")
    args = ap.parse_args()
    runs = load(args.folder)
    bins = collections.Counter(d["projective"]["bin"] for d in runs.values())
    print(f"{len(runs)} scenes with both distances ({dict(bins)})\n")
    for bin_type in ("full", "low"):
        c = {dist: curves(runs, dist, bin_type) for dist in DISTANCES}
        if not c["projective"]:
            continue
        print(f"Band error (mm), {bin_type} bins, mean over {bins[bin_type]} scenes:\n")
        head = " | ".join(f"{m} {d}" for m in METHODS for d in DISTANCES)
        print(f"| views | {head} |")
        print("|---" * (1 + 2 * len(METHODS)) + "|")
        views = [v for v, _ in c["projective"]["tsdf"]]
        for k, v in enumerate(views):
            cells = []
            for m in METHODS:
                for d in DISTANCES:
                    pts = dict(c[d].get(m, []))
                    cells.append(f"{pts[v]:.3f}" if v in pts else "-")
            print(f"| {v} | " + " | ".join(cells) + " |")
        print()
    for bin_type in (None, "full", "low"):
        label = "all scenes" if bin_type is None else f"{bin_type} bins"
        print(f"Table 1 pooled, {label}: mean distance mm / outliers % / completeness %\n")
        print("| method | projective | incidence |")
        print("|---|---|---|")
        p = {d: pooled(runs, d, bin_type) for d in DISTANCES}
        for m in METHODS:
            print(f"| {m} | " + " | ".join("{:.3f} / {:.2f} / {:.2f}".format(*p[d][m]) for d in DISTANCES) + " |")
        print()
    if args.svg:
        svg(runs, args.svg)


if __name__ == "__main__":
    main()
