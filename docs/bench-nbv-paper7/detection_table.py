#!/usr/bin/env python3
"""Prints docs/nbv.md's detection tables from bench-nbv's pooled output (its --out-json file or
results.json's `nbv` section): the PPF detection rate (%) per strategy and checkpoint, per bin."""
import json
import sys

doc = json.load(open(sys.argv[1]))
nbv = doc.get("nbv", doc)
strategies = ["nbv", "dome", "random", "coverage", "oracle"]
for b in ["full", "low", "total"]:
    print(f"\n| {b} bins, views | " + " | ".join(strategies) + " |")
    print("|---" * (len(strategies) + 1) + "|")
    rows = {}
    for s in strategies:
        for p in nbv["curves"][s][b]:
            d = p.get("detection_pct")
            cell = "-" if d is None else f"{d:.1f}"
            if s == "random" and p.get("detection_pct_sd") is not None:
                cell += f" ({p['detection_pct_sd']:.1f})"
            rows.setdefault(p["views"], {})[s] = cell
    for v in sorted(rows):
        print(f"| {v} | " + " | ".join(rows[v].get(s, "") for s in strategies) + " |")
    a = nbv["all_views"][b]
    if a.get("detection_pct") is not None:
        print(f"| all | {a['detection_pct']:.1f} | | | | |")
