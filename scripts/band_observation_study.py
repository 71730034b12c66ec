#!/usr/bin/env python3
"""Why the PSDF's band error (Fig. 8) is above TSDF's: an analysis of study_band_observations' output.

Reads <dir>/header.json, voxels.f32 and observations.f32 (bench/band_observation_study.cpp) and
1. replays both updates from the recorded observations (TSDF: the plain mean of F; PSDF: SPEC §7 in
   float64, written from the SPEC, not from psdf.h) and checks them against the fused volumes'
   final states: the recording is complete only if both agree;
2. splits each observation's error e = F - d (d the exact signed distance of the voxel centre) into
   the depth error cos(theta) (Z - Z_exact) and the distance model's error F_exact - d;
3. runs other estimators over the same observations (noise-free depth, weights 1 / tau^2, scaled tau,
   median) and reports their band errors;
4. relates tau and pi to the observations' real errors.
Prints Markdown tables; --json writes the numbers.

    scripts/band_observation_study.py DIR [DIR ...] [--json out.json]
"""
import argparse
import json
import math
import os
import sys

import numpy as np


def load(d):
    h = json.load(open(os.path.join(d, "header.json")))
    vox = np.fromfile(os.path.join(d, "voxels.f32"), dtype=np.float32).reshape(-1, len(h["voxel_fields"]))
    obs = np.fromfile(os.path.join(d, "observations.f32"), dtype=np.float32).reshape(-1, len(h["observation_fields"]))
    assert vox.shape[0] == h["voxels"] and obs.shape[0] == h["observations"], d
    V = {name: vox[:, i].astype(np.float64) for i, name in enumerate(h["voxel_fields"])}
    O = {name: obs[:, i].astype(np.float64) for i, name in enumerate(h["observation_fields"])}
    O["voxel"] = O["voxel"].astype(np.int64)
    O["view"] = O["view"].astype(np.int64)
    order = np.lexsort((O["view"], O["voxel"]))
    O = {k: v[order] for k, v in O.items()}
    return h, V, O


def by_view(O, views):
    """Row indices of each view's observations (at most one per voxel and view)."""
    order = np.argsort(O["view"], kind="stable")
    bounds = np.searchsorted(O["view"][order], np.arange(views + 1))
    return [order[bounds[k]:bounds[k + 1]] for k in range(views)]


def psdf_replay(h, O, n, tau2, pi, per_view, warmup=0):
    """SPEC §7 in float64: returns mu, sigma2, a, b, count and each observation's C1 (NaN: not used).
    warmup > 0 (not SPEC §7, an experiment): C1 = 1 in the mean and variance update of a voxel's
    first `warmup` observations, so that a wrong first observation cannot anchor the posterior."""
    kappa = h["kappa"]
    U = h["uniform"]
    floor = h["var_floor"]
    mu = np.zeros(n); s2 = np.zeros(n); a = np.zeros(n); b = np.zeros(n); cnt = np.zeros(n, dtype=np.int64)
    C1_of = np.full(len(O["F"]), np.nan)
    for rows in per_view:
        rows = rows[~np.isnan(tau2[rows])]
        if len(rows) == 0:
            continue
        v = O["voxel"][rows]
        F = O["F"][rows]; t2 = tau2[rows]; p = pi[rows]
        first = cnt[v] == 0
        vf = v[first]
        mu[vf] = F[first]; s2[vf] = t2[first]; a[vf] = kappa * p[first]; b[vf] = kappa * (1 - p[first])
        cnt[vf] = 1  # a first observation has no C1 (it is the prior): C1_of stays NaN
        r = rows[~first]; v = v[~first]; F = F[~first]; t2 = t2[~first]; p = p[~first]
        m0, var0, a0, b0 = mu[v], np.maximum(s2[v], floor), a[v], b[v]
        sn = 1.0 / (1.0 / var0 + 1.0 / t2)
        m = sn * (m0 / var0 + F / t2)
        c1 = p * np.exp(-0.5 * (F - m0) ** 2 / (var0 + t2)) / np.sqrt(2 * math.pi * (var0 + t2))
        c2 = (1 - p) * U
        C1 = c1 / (c1 + c2); C2 = 1 - C1
        f = C1 * (a0 + 1) / (a0 + b0 + 1) + C2 * a0 / (a0 + b0 + 1)
        e = (C1 * (a0 + 1) * (a0 + 2) / ((a0 + b0 + 1) * (a0 + b0 + 2)) +
             C2 * a0 * (a0 + 1) / ((a0 + b0 + 1) * (a0 + b0 + 2)))
        a_new = (e - f) / (f - e / f)
        b_new = a_new * (1 - f) / f
        if warmup:
            C1 = np.where(cnt[v] < warmup, 1.0, C1); C2 = 1 - C1
        mu_new = C1 * m + C2 * m0
        s2_new = np.maximum(C1 * (sn + m * m) + C2 * (var0 + m0 * m0) - mu_new ** 2, floor)
        ok = (a_new > 0) & (b_new > 0) & np.isfinite(a_new) & np.isfinite(b_new)
        mu[v] = mu_new; s2[v] = s2_new
        a[v] = np.where(ok, a_new, a0); b[v] = np.where(ok, b_new, b0)
        cnt[v] += 1
        C1_of[r] = C1
    return mu, s2, a, b, cnt, C1_of


def group_mean(idx, values, n):
    s = np.bincount(idx, weights=values, minlength=n)
    c = np.bincount(idx, minlength=n)
    with np.errstate(invalid="ignore", divide="ignore"):
        return s / c, c


def median_per_voxel(idx, values, n):
    """The plain median of each voxel's values (idx sorted)."""
    out = np.full(n, np.nan)
    starts = np.searchsorted(idx, np.arange(n))
    ends = np.searchsorted(idx, np.arange(n), side="right")
    for i in range(n):
        if ends[i] > starts[i]:
            out[i] = np.median(values[starts[i]:ends[i]])
    return out


def band_error(est, exact, mask):
    return float(np.mean(np.abs(est[mask] - exact[mask])))


# The gate of the published paper-scale run (train split: kappa 5, sigma_thr 0.75 mm, pi_thr 0.4).
GATE_SIGMA_MM, GATE_PI = 0.75, 0.4


def analyse(d):
    h, V, O = load(d)
    n = len(V["x"]); views = h["views"]
    per_view = by_view(O, views)
    exact = V["exact_sdf"]
    res = {"dir": d, "scene": h["scene"], "voxels": n, "observations": len(O["F"]), "views": views,
           "inlier_model": h["inlier_model"], "kappa": h["kappa"], "distance": h["distance"]}

    # 1. Replays against the volumes: the recording is complete only if both agree.
    # Counts over every recorded voxel (a voxel the volume never saw has count 0 there), values
    # where observed. The PSDF is float32 in the volume and float64 here: a near-even C1 can tip
    # one update, so its mean and inlier ratio are checked at the 99th percentile and the largest
    # differences reported.
    tsdf_mean, tsdf_count = group_mean(O["voxel"], O["F"], n)
    obs_t = V["tsdf_weight"] > 0
    res["tsdf_replay_max_diff_mm"] = float(np.max(np.abs(tsdf_mean[obs_t] - V["tsdf_sdf"][obs_t])))
    res["tsdf_replay_count_mismatches"] = int(np.sum(tsdf_count != np.nan_to_num(V["tsdf_weight"])))
    mu, s2, a, b, cnt, C1 = psdf_replay(h, O, n, O["tau2"], O["pi"], per_view)
    obs_p = V["psdf_count"] > 0
    dmu = np.abs(mu[obs_p] - V["psdf_mu"][obs_p])
    dpi = np.abs(a[obs_p] / (a[obs_p] + b[obs_p]) - V["psdf_a"][obs_p] / (V["psdf_a"][obs_p] + V["psdf_b"][obs_p]))
    res["psdf_replay_max_diff_mm"] = float(np.max(dmu))
    res["psdf_replay_p99_diff_mm"] = float(np.percentile(dmu, 99))
    res["psdf_replay_inlier_ratio_max_diff"] = float(np.max(dpi))
    res["psdf_replay_inlier_ratio_p99_diff"] = float(np.percentile(dpi, 99))
    res["psdf_replay_count_mismatches"] = int(np.sum(cnt != np.nan_to_num(V["psdf_count"])))
    if (res["tsdf_replay_max_diff_mm"] > 1e-4 or res["tsdf_replay_count_mismatches"] or
            res["psdf_replay_p99_diff_mm"] > 1e-3 or res["psdf_replay_inlier_ratio_p99_diff"] > 1e-3 or
            res["psdf_replay_count_mismatches"]):
        raise SystemExit(f"{d}: the replay does not reproduce the fused volumes: {res}")

    # The band error over the voxels both observed (Fig. 8's set: observed, |d| <= band).
    both = obs_t & obs_p
    res["band_voxels_both"] = int(both.sum())
    res["band_error_tsdf_mm"] = band_error(V["tsdf_sdf"], exact, both)
    res["band_error_psdf_mm"] = band_error(V["psdf_mu"], exact, both)
    wthr = both & (V["tsdf_weight"] >= 3)
    res["band_error_wthr_mm"] = band_error(V["tsdf_sdf"], exact, wthr)

    # 2. Error split of every observation (unclamped, where the exact depth is known).
    d_obs = exact[O["voxel"]]
    e = O["F"] - d_obs
    depth_err = O["cosine"] * (O["depth"] - O["exact_depth"])
    F_exact = O["F"] - depth_err  # F had the depth been exact
    t = h["truncation_mm"]
    unclamped = (O["F"] < t) & (O["exact_depth"] > 0) & (np.abs(F_exact) <= t)
    res["obs_mean_abs_error_mm"] = float(np.mean(np.abs(e)))
    res["obs_share_error_over_half_mm"] = float(np.mean(np.abs(e) > 0.5))
    res["obs_share_clamped"] = float(np.mean(O["F"] >= t))
    res["obs_mean_abs_depth_error_mm"] = float(np.mean(np.abs(depth_err[unclamped])))
    res["obs_mean_abs_model_error_mm"] = float(np.mean(np.abs(F_exact[unclamped] - d_obs[unclamped])))

    # 3. The first observation: a wrong one anchors the posterior.
    used = np.nonzero(~np.isnan(O["tau2"]))[0]
    first_rows = used[np.r_[True, O["voxel"][used][1:] != O["voxel"][used][:-1]]]
    first_F = np.full(n, np.nan); first_F[O["voxel"][first_rows]] = O["F"][first_rows]
    bad = both & (np.abs(first_F - exact) > 0.5)
    good = both & (np.abs(first_F - exact) <= 0.5)
    res["bad_first_share"] = float(bad.sum() / both.sum())
    res["bad_first_psdf_mm"] = band_error(V["psdf_mu"], exact, bad)
    res["bad_first_tsdf_mm"] = band_error(V["tsdf_sdf"], exact, bad)
    res["good_first_psdf_mm"] = band_error(V["psdf_mu"], exact, good)
    res["good_first_tsdf_mm"] = band_error(V["tsdf_sdf"], exact, good)
    res["bad_first_stuck_share"] = float(np.mean(np.abs(V["psdf_mu"][bad] - first_F[bad]) < 0.2))

    # 4. Estimators over the same observations and voxels.
    est = {}
    est["TSDF: mean of F"] = tsdf_mean
    Fx = np.where(unclamped, F_exact, O["F"])
    est["mean of F with exact depth (distance model error only)"] = group_mean(O["voxel"], Fx, n)[0]
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(np.isnan(O["tau2"]), 0.0, 1.0 / np.where(np.isnan(O["tau2"]), 1.0, O["tau2"]))
        est["mean of F weighted 1 / tau^2"] = (np.bincount(O["voxel"], weights=w * O["F"], minlength=n) /
                                               np.bincount(O["voxel"], weights=w, minlength=n))
    est["median of F"] = median_per_voxel(O["voxel"], O["F"], n)
    variants = {"PSDF (SPEC §7, the published run's)": (mu, s2, a, b)}
    for c in (2.0, 4.0):
        variants[f"PSDF, tau x {c:g}"] = psdf_replay(h, O, n, O["tau2"] * c * c, O["pi"], per_view)[:4]
    for fl in (0.2, 0.3, 0.5):
        variants[f"PSDF, tau floor {fl:g} mm"] = psdf_replay(h, O, n, np.maximum(O["tau2"], fl * fl), O["pi"],
                                                               per_view)[:4]
    variants["PSDF, tau = 0.5 mm"] = psdf_replay(h, O, n, np.where(np.isnan(O["tau2"]), np.nan, 0.25), O["pi"],
                                                 per_view)[:4]
    variants["PSDF, pi = 1 - 1e-4"] = psdf_replay(h, O, n, O["tau2"], np.where(np.isnan(O["pi"]), np.nan, 1 - 1e-4),
                                                  per_view)[:4]
    variants["PSDF, C1 = 1 for the first 5 observations"] = psdf_replay(h, O, n, O["tau2"], O["pi"], per_view,
                                                                         warmup=5)[:4]
    variants["PSDF, tau floor 0.3 mm and C1 = 1 for the first 5"] = psdf_replay(
        h, O, n, np.maximum(O["tau2"], 0.09), O["pi"], per_view, warmup=5)[:4]
    res["estimators"] = {k: {"band_error_mm": band_error(v, exact, both & np.isfinite(v))} for k, v in est.items()}
    for k, (m_, s2_, a_, b_) in variants.items():
        with np.errstate(invalid="ignore", divide="ignore"):
            g = both & (np.sqrt(s2_) < GATE_SIGMA_MM) & (a_ / (a_ + b_) > GATE_PI)
        res["estimators"][k] = {"band_error_mm": band_error(m_, exact, both),
                                "gated_share": float(g.sum() / both.sum()),
                                "gated_band_error_mm": band_error(m_, exact, g),
                                "tsdf_on_gated_mm": band_error(V["tsdf_sdf"], exact, g)}

    # 5. tau against the observations' real depth errors; C1 against the error.
    # Quintiles by rank (ties at the sigma floor would fall into two bins by value).
    keep = unclamped & ~np.isnan(O["tau2"])
    tau_u = np.sqrt(O["tau2"][keep]); de = np.abs(depth_err[keep])
    res["tau_bins"] = []
    for part in np.array_split(np.argsort(tau_u, kind="stable"), 5):
        res["tau_bins"].append({"tau_lo": float(tau_u[part].min()), "tau_hi": float(tau_u[part].max()),
                                "n": int(len(part)), "median_tau": float(np.median(tau_u[part])),
                                "rms_depth_error": float(np.sqrt(np.mean(de[part] ** 2)))})
    good_c1 = ~np.isnan(C1)
    res["C1_bins"] = []
    for lo, hi in ((0, 0.1), (0.1, 0.5), (0.5, 0.9), (0.9, 1.0001)):
        m = good_c1 & (C1 >= lo) & (C1 < hi)
        res["C1_bins"].append({"lo": lo, "hi": min(hi, 1.0), "share": float(m.sum() / good_c1.sum()),
                               "mean_abs_error": float(np.mean(np.abs(e[m]))) if m.any() else None})
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--json")
    args = ap.parse_args()
    results = [analyse(d) for d in args.dirs]
    name = lambda r: "/".join(r["scene"].rstrip("/").split("/")[-2:])
    print("| scene | views | band voxels | replay: TSDF max / PSDF p99 diff (mm) | TSDF | W_thr | PSDF | "
          "observations off by > 0.5 mm | first observation off by > 0.5 mm: voxels | PSDF / TSDF there | "
          "PSDF still within 0.2 mm of it | PSDF / TSDF elsewhere |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        print(f"| {name(r)} | {r['views']} | {r['band_voxels_both']} | {r['tsdf_replay_max_diff_mm']:.0e} / "
              f"{r['psdf_replay_p99_diff_mm']:.0e} (max {r['psdf_replay_max_diff_mm']:.0e}) | {r['band_error_tsdf_mm']:.3f} | {r['band_error_wthr_mm']:.3f} | "
              f"{r['band_error_psdf_mm']:.3f} | {100 * r['obs_share_error_over_half_mm']:.1f} % | "
              f"{100 * r['bad_first_share']:.1f} % | {r['bad_first_psdf_mm']:.3f} / {r['bad_first_tsdf_mm']:.3f} | "
              f"{100 * r['bad_first_stuck_share']:.0f} % | {r['good_first_psdf_mm']:.3f} / {r['good_first_tsdf_mm']:.3f} |")
    print("\n| estimator (band error, mm; PSDF rows: [share of band voxels through the gate, their error, TSDF's "
          "error on them]) | " + " | ".join(name(r) for r in results) + " |")
    print("|---|" + "---|" * len(results))
    for k in results[0]["estimators"]:
        cells = []
        for r in results:
            x = r["estimators"][k]
            c = f"{x['band_error_mm']:.3f}"
            if "gated_share" in x:
                c += f" [{100 * x['gated_share']:.1f} %, {x['gated_band_error_mm']:.3f}, {x['tsdf_on_gated_mm']:.3f}]"
            cells.append(c)
        print(f"| {k} | " + " | ".join(cells) + " |")
    print("\n| scene | tau bin (mm): median tau -> rms of the depth error along F (mm) |\n|---|---|")
    for r in results:
        print(f"| {name(r)} | " + ", ".join(f"{t['median_tau']:.3f} -> {t['rms_depth_error']:.3f}" for t in r["tau_bins"])
              + " |")
    print("\n| scene | C1 < 0.1 | 0.1-0.5 | 0.5-0.9 | >= 0.9 (share of the observations after a voxel's first, mean abs error mm) |\n|---|---|---|---|---|")
    for r in results:
        print(f"| {name(r)} | " + " | ".join(f"{100 * c['share']:.1f} %, {c['mean_abs_error']:.3f}" for c in r["C1_bins"]) + " |")
    if args.json:
        json.dump(results, open(args.json, "w"), indent=1)


if __name__ == "__main__":
    sys.exit(main())
