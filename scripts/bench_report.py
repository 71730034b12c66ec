#!/usr/bin/env python3
"""Turns Google Benchmark JSON files into docs/benchmarks.md: the commit, the machine, and every
peer side by side with binfuse as ratios (peer time / binfuse time: > 1 means binfuse is faster)."""
import json
import platform
import subprocess
import sys
from collections import defaultdict


def sh(cmd):
    try:
        return subprocess.check_output(cmd, shell=True, text=True, stderr=subprocess.DEVNULL).strip()
    except subprocess.CalledProcessError:
        return "unknown"


contexts = {}


def load(paths):
    runs = []
    context = None
    for p in paths:
        with open(p) as f:
            data = json.load(f)
        context = context or data.get("context", {})
        contexts[p] = data.get("context", {})
        for b in data.get("benchmarks", []):
            if b.get("run_type", "iteration") != "iteration":
                continue
            b["_file"] = p
            runs.append(b)
    return runs, context or {}


def ms(b):
    unit = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
    return b["real_time"] * unit


def fusion_tables(runs):
    by = {}
    for b in runs:
        name = b["name"].split("/")[0]
        by[(name, b.get("label", ""))] = b
    out = []
    datasets = sorted({label for (_, label) in by})
    if not any(k[0].startswith("BM_Integrate_") for k in by):
        return out
    out.append("### TSDF integration, time per frame (same frames, voxel size, truncation, block size 8)\n")
    out.append("| data | binfuse ms/frame | Open3D VoxelBlockGrid ms/frame | ratio | Open3D ScalableTSDFVolume ms/frame | ratio | blocks binfuse / Open3D | bytes per voxel binfuse / Open3D |")
    out.append("|---|---|---|---|---|---|---|---|")
    for d in datasets:
        ours = by.get(("BM_Integrate_binfuse_tsdf", d))
        if not ours:
            continue
        f = ours.get("frames", 1)
        t = ms(ours) / f
        row = [d, f"{t:.1f}"]
        for peer in ("BM_Integrate_open3d_vbg", "BM_Integrate_open3d_scalable"):
            p = by.get((peer, d))
            if p:
                tp = ms(p) / p.get("frames", 1)
                row += [f"{tp:.1f}", f"{tp / t:.2f}x"]
            else:
                row += ["n/a", ""]
        vbg = by.get(("BM_Integrate_open3d_vbg", d), {})
        row.append(f"{int(ours.get('blocks', 0))} / {int(vbg.get('blocks', 0))}")
        row.append(f"{ours.get('bytes_per_voxel', 0):.0f} / {vbg.get('bytes_per_voxel', 0):.0f}")
        out.append("| " + " | ".join(row) + " |")
    out.append("")
    def per_frame(b):
        return ms(b) / b.get("frames", 1)

    psdf_rows, alloc_rows = [], []
    for d in datasets:
        ours = by.get(("BM_Integrate_binfuse_tsdf", d))
        psdf = by.get(("BM_Integrate_binfuse_psdf", d))
        at = by.get(("BM_Integrate_allocated_binfuse_tsdf", d))
        ap = by.get(("BM_Integrate_allocated_binfuse_psdf", d))
        vbg = by.get(("BM_Integrate_open3d_vbg", d))
        tv = per_frame(vbg) if vbg else None
        if ours and psdf:
            t, tp = per_frame(ours), per_frame(psdf)
            row = [d, f"{tp:.1f}", f"{tp / t:.2f}x", f"{tv / tp:.2f}x" if tv is not None else "n/a",
                   f"{psdf.get('bytes_per_voxel', 0):.0f}"]
            psdf_rows.append("| " + " | ".join(row) + " |")
        if at and ap:
            t, tp = per_frame(at), per_frame(ap)
            row = [d, f"{t:.1f}", f"{tp:.1f}", f"{tp / t:.2f}x"] + ([f"{tv:.1f}", f"{tv / t:.2f}x"] if tv is not None else ["n/a", ""])
            alloc_rows.append("| " + " | ".join(row) + " |")
    if psdf_rows:
        out.append("### PSDF integration (same engine, per-pixel sigma and pi given)\n")
        out.append("| data | binfuse PSDF ms/frame | PSDF / binfuse TSDF time | Open3D VBG TSDF / binfuse PSDF time | bytes per voxel |")
        out.append("|---|---|---|---|---|")
        out += psdf_rows
        out.append("")
    if alloc_rows:
        out.append("### The same with the blocks allocated before the timing (as the Open3D peer's map and voxel buffers)\n")
        out.append("Each iteration resets the voxels of a grid that already holds every block, outside the timing: the voxel loop and block look-ups alone, without first touching fresh memory.\n")
        out.append("| data | binfuse TSDF ms/frame | binfuse PSDF ms/frame | PSDF / TSDF time | Open3D VBG ms/frame | Open3D / binfuse TSDF time |")
        out.append("|---|---|---|---|---|---|")
        out += alloc_rows
        out.append("")
    settings = [b for b in runs if b["name"].startswith("BM_Open3dVbgSetting/")]
    if settings:
        out.append("### Open3D VoxelBlockGrid peer: settings tried (7scenes, 50 frames, all cores)\n")
        out.append("| setting | Open3D ms/frame |")
        out.append("|---|---|")
        for b in settings:
            out.append(f"| {b.get('label', '')} | {ms(b) / b.get('frames', 1):.1f} |")
        out.append("")
    out.append("### Mesh extraction (marching cubes over the whole volume)\n")
    out.append("| data | binfuse ms | Open3D VoxelBlockGrid ms | ratio | triangles binfuse / Open3D | grid bytes per allocated voxel (binfuse, incl. hash map) |")
    out.append("|---|---|---|---|---|---|")
    for d in datasets:
        ours = by.get(("BM_Mesh_binfuse_tsdf", d))
        if not ours:
            continue
        p = by.get(("BM_Mesh_open3d_vbg", d))
        row = [d, f"{ms(ours):.1f}"]
        if p:
            row += [f"{ms(p):.1f}", f"{ms(p) / ms(ours):.2f}x", f"{int(ours.get('triangles', 0))} / {int(p.get('triangles', 0))}"]
        else:
            row += ["aborts (Open3D assertion)", "", f"{int(ours.get('triangles', 0))} / -"]
        row.append(f"{ours.get('grid_bytes_per_allocated_voxel', 0):.2f}")
        out.append("| " + " | ".join(row) + " |")
    out.append("")
    return out


# (file, binfuse benchmark, peer benchmark, what): ratio rows for the other modules' peers.
PEER_PAIRS = [
    ("bench_stereo", "BM_Confidence/", "BM_StereoSGBM/",
     "confidence of a 1280x1024 pattern pair vs OpenCV StereoSGBM (MODE_SGBM, same shift range), 2 threads"),
    ("bench_geometry", "BM_GeometricSigma_DepthMap/24/2/", "BM_PclMovingLeastSquares/24/2/",
     "geometric sigma of a 1280x1024 depth map (N = 24) vs PCL MovingLeastSquares order 2, 2 threads"),
    ("bench_geometry", "BM_GeometricSigma_DepthMap/24/1/", "BM_PclMovingLeastSquares/24/1/",
     "the same, 1 thread"),
    ("bench_eval", "BM_ClosestPointDistance_Binfuse/2/", "BM_ClosestPointDistance_Open3d/2/",
     "exact closest-point distance of 1 M points to a 48 k-triangle truth vs Open3D RaycastingScene, 2 threads"),
    ("bench_pose", "BM_Train_binfuse/", "BM_Train_opencv/",
     "PPF training, procedural Gear (d = 45 mm) vs OpenCV PPF3DDetector(0.05, 0.05, 30), 2 threads"),
    ("bench_pose", "BM_Match_binfuse/0/2/0/", "BM_Match_opencv/0/",
     "PPF matching (no ICP), simulated low bin, top-centre view, same cloud, 2 threads"),
    ("bench_pose", "BM_Match_binfuse/1/2/0/", "BM_Match_opencv/1/",
     "PPF matching (no ICP), simulated full bin, top-centre view, same cloud, 2 threads"),
    ("bench_pose", "BM_Match_binfuse/2/2/0/", "BM_Match_opencv/2/",
     "PPF matching (no ICP), the same full bin fused (PSDF, 12 views), same cloud, 2 threads"),
]


def pose_full_res_rows(runs):
    """The whole detection (preprocessing included) on the full-resolution fused mesh against issue
    13's budget of 5 s per part and cloud on 2 cores."""
    out = []
    for b in runs:
        if not b["name"].startswith("BM_Detect_full_res_binfuse/"):
            continue
        wall = ms(b) / 1e3
        cpu = b["cpu_time"] * {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b.get("time_unit", "ns")]
        verdict = "pass" if wall <= 5.0 else "over"
        out.append(f"| {b.get('label', '')} | <= 5 s | {wall:.2f} s ({verdict}) | {cpu:.2f} s | {int(b.get('input_points', 0))} / "
                   f"{int(b.get('cropped_points', 0))} / {int(b.get('scene_points', 0))} | "
                   f"{b.get('preprocess_s', 0):.2f} / {b.get('voting_s', 0):.2f} / {b.get('clustering_s', 0):.2f} / "
                   f"{b.get('icp_s', 0):.2f} | {b.get('votes', 0) / 1e9:.2f} G | {b['detection_rate_percent']:.1f} "
                   f"(k = {int(b.get('k', 0))}) | {int(b.get('correct_of_top20', 0))} |")
    if out:
        out = ["### PPF detection of one part in a fused full-resolution bin (issue 13 budget: <= 5 s, 2 threads)\n",
               "The whole `pose::detect` on the raw mesh (preprocessing included). The main thread's CPU time is",
               "about the wall time of an unshared machine (the two threads split the work evenly); when the run's",
               "load average exceeds the cores, the wall time is not representative.\n",
               "| input | budget | wall | main-thread CPU | points: input / cropped / scene | preprocess / voting / clustering / ICP s "
               "| table entries visited | detection rate % | correct of top 20 |",
               "|---|---|---|---|---|---|---|---|---|"] + out + [""]
    return out


def pose_rows(runs):
    """Detection rates of binfuse and OpenCV on the bench_pose clouds (SPEC §10.2 protocol)."""
    out = pose_full_res_rows(runs)
    rates = []
    for b in runs:
        if "detection_rate_percent" in b and not b["name"].startswith("BM_Detect_full_res"):
            rates.append(f"| {b['name'].split('/iterations')[0]} | {b.get('label', '')} | {ms(b):.0f} | "
                         f"{b['detection_rate_percent']:.1f} | {int(b.get('k', 0))} |")
    if rates:
        out += ["### detection rate on the same clouds (visib_fract >= 0.5, top-k, ADD-S < 0.1 d)\n",
                "| benchmark | cloud | time (ms) | detection rate % | k |", "|---|---|---|---|---|"] + rates + [""]
    return out


def sim_rows(runs, context):
    """The simulator's figures: the generator's full-scale view (pattern, projector-off and sprayed
    pairs, both matchers, visibility) against issue 13's 1.2 s budget, the render + matcher view against
    issue 3's 3 s requirement, 0.5 scale per view, the whole 88-view bin at 0.5 scale, the stages of a
    full-scale view, and the renderer's rays/s against Embree's single-ray ceiling."""
    by = {b["name"].split("/min_time")[0].split("/iterations")[0].split("/real_time")[0]: b for b in runs}

    def row(key, what, need=None, per=1):
        b = by.get(key)
        if not b:
            return None
        wall, cpu = ms(b) / 1e3 / per, b["cpu_time"] * {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[
            b.get("time_unit", "ns")] / per
        verdict = "" if need is None else (" (pass)" if wall <= need else " (over)")
        rays = b.get("rays_per_s")
        return (f"| {what} | {'' if need is None else f'<= {need:g} s'} | {wall:.2f} s{verdict} | {cpu:.2f} s | "
                f"{'' if rays is None else f'{rays / 1e6:.2f} M/s'} |")

    rows = [row("BM_GeneratorViewComplete/100/40", "generator view, full scale, inclined (view 40, 256 shifts): "
                "pattern, projector-off and sprayed pairs, 2 matchers, visibility, realism (issue 13)", 1.2),
            row("BM_GeneratorViewComplete/100/0", "generator view, full scale, top-centre (issue 13)", 1.2),
            row("BM_GeneratorViewComplete/50/40", "generator view, 0.5 scale, inclined"),
            row("BM_ViewPatternPairAndMatcher/100/0", "view, full scale, top-centre: render L+R pattern + matcher (issue 3)", 3.0),
            row("BM_ViewPatternPairAndMatcher/100/40", "view, full scale, inclined (view 40) (issue 3)", 3.0),
            row("BM_ViewPatternPairAndMatcher/50/0", "view, 0.5 scale, top-centre"),
            row("BM_ViewPatternPairAndMatcher/50/40", "view, 0.5 scale, inclined"),
            row("BM_RenderOnly", "render only (L+R pattern pair, full scale, inclined)"),
            row("BM_EmbreeSingleRayCeiling", "Embree ceiling: rtcIntersect1 camera rays, same scene and view, no shading"),
            row("BM_WholeBin88ViewsHalfScale", "whole full bin: pile + 88 views at 0.5 scale, written to disk"),
            row("BM_WholeBin88ViewsHalfScale", "the same, per view", per=88)]
    rows = [r for r in rows if r]
    if not rows:
        return []
    out = ["### simulator time per view, per bin, rays per second\n",
           "| what | budget | wall | calling-thread CPU | rays/s |", "|---|---|---|---|---|"] + rows + [""]
    stages = by.get("BM_GeneratorViewStages")
    if stages:
        parts = [("render_s", "render (both cameras, all three pairs, sensor)"), ("matcher_s", "one matcher"),
                 ("matcher_1thread_s", "one matcher on one thread"),
                 ("two_matchers_concurrent_s", "raw and sprayed matchers side by side"),
                 ("visibility_s", "visibility"), ("mask_s", "right-visible mask"), ("realism_s", "realism")]
        out.append("Stages of the full-scale inclined view, each timed on its own (wall): " + "; ".join(
            f"{what} {stages[k]:.2f} s" for k, what in parts if k in stages) + ".\n")
    load = ", ".join(f"{x:.1f}" for x in context.get("load_avg", [])) or "n/a"
    render, ceiling = by.get("BM_RenderOnly"), by.get("BM_EmbreeSingleRayCeiling")
    if render and ceiling and render.get("rays_per_s") and ceiling.get("rays_per_s"):
        out.append(f"The renderer (camera, shadow and mirror rays of both cameras, with shading) runs at "
                   f"{100 * render['rays_per_s'] / ceiling['rays_per_s']:.0f} % of Embree's own single-ray rate for "
                   f"bare camera rays on the same scene ({render['rays_per_s'] / 1e6:.2f} vs "
                   f"{ceiling['rays_per_s'] / 1e6:.2f} M rays/s; the rest is shading). Budgets are for "
                   f"the 2-core machine to itself: wall times grow with the load average of the run ({load}), "
                   f"the calling-thread CPU much less (see docs/simulator.md, Performance).\n")
    return out


def observation_rows(runs):
    """Issue 13's budget: the PSDF observation of one 1280x1024 view (what fusion::build_observation
    computes after reading the files) against 0.25 s on 2 cores, and its parts on the same view."""
    by = {b["name"].split("/min_time")[0].split("/real_time")[0]: b for b in runs}
    specs = [("BM_PsdfObservation/0", "PSDF observation of a 1280x1024 view (confidence + pi + sigma)", 0.25),
             ("BM_PsdfObservation/64", "the same, confidence with per-tile shift ranges (an approximation, docs/confidence.md)", 0.25),
             ("BM_ObservationConfidence/0", "part: confidence C (NCC cost curves + MLM) over the view's shift range", None),
             ("BM_ObservationConfidence/64", "part: confidence C with per-tile shift ranges (approximation)", None),
             ("BM_ObservationInlierProbability", "part: inlier probability pi from C (1 thread)", None),
             ("BM_ObservationSigma", "part: geometric sigma (PCA + quadric over N = 24, direction depth)", None)]
    rows = []
    for key, what, budget in specs:
        b = by.get(key)
        if not b:
            continue
        t = ms(b)
        cpu = b["cpu_time"] * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
        verdict = "" if budget is None else (" (met)" if t <= budget * 1e3 else " (over)")
        shifts = b.get("shifts")
        rows.append(f"| {what} | {'' if budget is None else f'<= {budget * 1e3:.0f} ms'} | {t:.1f}{verdict} | "
                    f"{cpu:.1f} | {'' if shifts is None else int(shifts)} |")
    if not rows:
        return []
    return ["### issue 13: PSDF observation of one full-resolution view (2 threads)\n",
            "Analytic active-stereo view (plane + sphere + box, 1 310 720 pixels with depth, random-dot pattern "
            "projected and rendered by both cameras of the built-in Ensenso rig); a simulated Gear-bin view has "
            "0.73-0.81 M pixels with depth and 160-352 shifts (docs/confidence.md, docs/geometric-uncertainty.md). "
            "CPU ms is the whole process's CPU time (both threads): on a machine shared with other jobs, wall time "
            "includes waiting, and CPU / 2 is what two idle cores would take.\n",
            "| what | budget | wall ms | process CPU ms | shifts |", "|---|---|---|---|---|"] + rows + [""]


def nbv_rows(runs):
    """Issue 15's budget: choosing the next view among the 88 dome candidates with a 0.5 mm PSDF of a
    full bin in at most 0.5 s on 2 cores, with the time per candidate; and the planner's per-step update."""
    by = {b["name"].split("/min_time")[0].split("/real_time")[0]: b for b in runs}
    rows = []
    b = by.get("BM_ChooseNextViewOf88")
    if b:
        t = ms(b)
        n = b.get("candidates", 88)
        rows.append(f"| choose the next view among {int(n)} candidates ({int(b.get('rays_per_candidate', 0))} rays each, "
                    f"{int(b.get('blocks', 0))} blocks) | <= 500 ms | {t:.0f} ({'met' if t <= 500 else 'over'}) | "
                    f"{t / n:.2f} ms |")
    b = by.get("BM_UtilityUpdateAfterOneView")
    if b:
        rows.append(f"| update after fusing one view: carve its free space, refresh its {int(b.get('touched_blocks', 0))} "
                    f"blocks |  | {ms(b):.0f} |  |")
    if not rows:
        return []
    return ["### issue 15: next-best-view (2 threads)\n",
            "The analytic demo bin imaged at 1280x1024 from the simulator's full-bin dome; 12 views fused into a "
            "0.5 mm PSDF first (docs/nbv.md). Wall times on a shared machine include waiting (see the load above).\n",
            "| what | budget | wall ms | per candidate |", "|---|---|---|---|"] + rows + [""]


def peer_rows(name, runs):
    out = []
    for f, ours_prefix, peer_prefix, what in PEER_PAIRS:
        if f != name:
            continue
        ours = next((b for b in runs if b["name"].startswith(ours_prefix)), None)
        peer = next((b for b in runs if b["name"].startswith(peer_prefix)), None)
        if ours and peer:
            out.append(f"| {what} | {ms(ours):.1f} | {ms(peer):.1f} | {ms(peer) / ms(ours):.2f}x |")
    if out:
        out = ["### binfuse vs peer\n", "| what | binfuse ms | peer ms | ratio |", "|---|---|---|---|"] + out + [""]
    return out


def generic_table(runs, title):
    out = [f"### {title}\n", "| benchmark | label | time (ms) | counters |", "|---|---|---|---|"]
    for b in runs:
        counters = {k: v for k, v in b.items() if isinstance(v, (int, float)) and k not in (
            "real_time", "cpu_time", "iterations", "repetitions", "repetition_index", "threads",
            "family_index", "per_family_instance_index")}
        c = ", ".join(f"{k}={v:.4g}" for k, v in counters.items())
        out.append(f"| {b['name']} | {b.get('label', '')} | {ms(b):.2f} | {c} |")
    out.append("")
    return out


def whole_run_section(path):
    """docs/bench/whole_run.json (scripts/bench.sh): binfuse fuse and the Open3D Python loop as processes."""
    with open(path) as f:
        w = json.load(f)
    by = {r["command"]: r for r in w.get("results", [])}
    ours, peer = by.get("binfuse fuse"), by.get("Open3D Python")
    out = ["## whole run: `binfuse fuse` against Open3D from Python\n",
           f"Run {w.get('date', '?')} ({w.get('num_cpus', '?')} cores), load average {w.get('load_avg', 'n/a')}. "
           f"`{w.get('manifest', '')}` (50 real 7-Scenes frames, 640x480), `{w.get('fuse_args', '')}`, block size 8, "
           "all cores each. Both timed as whole processes by hyperfine (1 warm-up, 5 runs, median): binfuse "
           "reads the PNGs, integrates, meshes and writes a binary PLY; the peer is bench/open3d_python_fuse.py, "
           "Open3D 0.16's VoxelBlockGrid driven from Python as its integration tutorial does (cv2.imread, "
           "compute_unique_block_coordinates + integrate per frame, extract_triangle_mesh, write_triangle_mesh). "
           "ratio = peer time / binfuse time.\n",
           "| what | binfuse s | Open3D Python s | ratio |", "|---|---|---|---|"]
    if ours and peer:
        out.append(f"| whole process, median of {len(ours['times'])} | {ours['median']:.2f} | {peer['median']:.2f} | "
                   f"{peer['median'] / ours['median']:.2f}x |")
        out.append(f"| fastest run | {ours['min']:.2f} | {peer['min']:.2f} | {peer['min'] / ours['min']:.2f}x |")
    out.append("")
    load = w.get("load_avg") or [0]
    if load[0] > (w.get("num_cpus") or 2):
        out.append(f"**Not representative:** the load average ({load[0]:.1f}) exceeded the {w.get('num_cpus')} cores; "
                   "Open3D's OpenMP loops lose far more than binfuse's TBB tasks when other processes take a core, "
                   "so this ratio overstates binfuse's lead. Rerun on a quiet machine.\n")
    ph = w.get("open3d_phases", {})
    if ph:
        out.append("Open3D Python, phases of one run (s): " + ", ".join(
            f"{k[:-2]} {ph[k]:.3f}" for k in ("import_s", "read_s", "integrate_s", "extract_s", "write_s") if k in ph)
            + f"; integration {ph.get('integrate_ms_per_frame', 0):.1f} ms/frame, {ph.get('blocks', 0)} blocks, "
            f"{ph.get('triangles', 0)} triangles.\n")
    if w.get("binfuse_summary"):
        out.append(f"binfuse's own summary line: `{w['binfuse_summary']}`\n")
    return out


def python_binding_section(path):
    """docs/bench/python_binding.json (bench/python_binding_bench.py): one integration from C++ and from Python."""
    with open(path) as f:
        w = json.load(f)
    out = ["## Python binding: the same integration from C++ and from Python\n",
           f"Run {w.get('date', '?')} ({w.get('num_cpus', '?')} cores), load average {w.get('load_avg', 'n/a')}, "
           f"Python {w.get('python', '?')}. {w.get('views', '?')} views of the analytic bin at {w.get('image', '?')} "
           f"(`binfuse analytic-scene --scale 1`), voxel {w.get('voxel_mm')} mm, truncation {w.get('truncation_mm')} "
           "mm, each iteration into a fresh volume. C++: bench/python_binding_bench.cpp (Google Benchmark) calls "
           "what the module calls; Python: binfuse.TsdfVolume.integrate / PsdfVolume.integrate (with sigma and pi "
           "maps) on the same numpy frames. The sides alternate over "
           f"{len(w.get('rounds', []))} rounds; medians. Issue 14 asks for at most 5 % overhead.\n",
           "| integrate one view | C++ ms | Python ms | Python overhead | limit |", "|---|---|---|---|---|"]
    for r in w.get("rows", []):
        out.append(f"| {r['method']} {w.get('image', '')} | {r['cxx_ms_per_view']:.1f} | {r['python_ms_per_view']:.1f} | "
                   f"{r['overhead_pct']:+.1f} % | {r['limit_pct']:.0f} % |")
    out.append("")
    load = w.get("load_avg") or [0]
    if load[0] > (w.get("num_cpus") or 2):
        out.append(f"**Not representative:** the load average ({load[0]:.1f}) exceeded the {w.get('num_cpus')} cores "
                   "(the sides alternate, so load hits both; the ratio is the figure to read).\n")
    if w.get("note"):
        out.append(f"Conditions: {w['note']}\n")
    return out


def main(paths):
    whole = [p for p in paths if p.endswith("whole_run.json")]
    binding = [p for p in paths if p.endswith("python_binding.json")]
    paths = [p for p in paths if p not in whole and p not in binding]
    runs, ctx = load(paths)
    commit = sh("git rev-parse --short HEAD")
    # The benchmark outputs themselves (docs/) do not count as changes to the measured code.
    dirty = sh("git status --porcelain --untracked-files=no -- . ':(exclude)docs'")
    cpu = sh("lscpu | sed -n 's/^Model name: *//p'")
    lines = ["# Benchmarks", "",
             "Generated by `make bench` (scripts/bench.sh, scripts/bench_report.py) from the Google Benchmark",
             "JSON in docs/bench/. Peers run in the same process on the same data; ratio = peer time / binfuse",
             "time (> 1: binfuse is faster). Numbers from a shared 2-core machine vary by +-15% between runs.", "",
             f"- report written at commit `{commit}`{' (with uncommitted changes)' if dirty else ''}; the sections "
             "below may come from earlier runs (a filtered `make bench` reruns one): each names its own date",
             f"- date of the Google Benchmark context: {ctx.get('date', 'unknown')}",
             f"- machine writing this report: {cpu}, {platform.system()} {platform.release()} (each section names the date, cores, clock and load of its own run)",
             f"- load average during the run: {ctx.get('load_avg', 'n/a')}",
             f"- library build: {ctx.get('library_build_type', 'n/a')} (Google Benchmark's own build type, not binfuse's; binfuse is -O3)",
             ""]
    groups = defaultdict(list)
    for b in runs:
        groups[b["_file"]].append(b)
    for f, rs in sorted(groups.items()):
        name = f.split("/")[-1].replace(".json", "")
        lines.append(f"## {name}\n")
        c = contexts.get(f, {})
        if c:
            lines.append(f"Run {c.get('date', '?')} on {c.get('host_name', '?')} ({c.get('num_cpus', '?')} cores at "
                         f"{c.get('mhz_per_cpu', '?')} MHz), load average {c.get('load_avg', 'n/a')}.\n")
        if name == "bench_fusion":
            load_1m = (c.get("load_avg") or [0])[0]
            if load_1m > (c.get("num_cpus") or 2):
                lines.append(f"**Not representative:** load average {load_1m:.1f} on {c.get('num_cpus')} cores; "
                             "the Open3D peers (OpenMP) slow down far more than binfuse under load.\n")
            lines += fusion_tables(rs)
        lines += peer_rows(name, rs)
        if name == "bench_pose":
            lines += pose_rows(rs)
        if name == "bench_sim":
            lines += sim_rows(rs, c)
        if name == "bench_stereo":
            lines += observation_rows(rs)
        if name == "bench_nbv":
            lines += nbv_rows(rs)
        lines += generic_table(rs, "all runs")
    for p in whole:
        lines += whole_run_section(p)
    for p in binding:
        lines += python_binding_section(p)
    print("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1:])
