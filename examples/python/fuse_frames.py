#!/usr/bin/env python3
"""Fuses depth frames pushed from numpy arrays with the binfuse Python module.

1. TSDF: the shared 7-Scenes frames (real Kinect v1 depth), loaded as numpy arrays, integrated one by
   one; prints the mesh size, TSDF against TSDF w/ W_thr = 3 (vertices seen by at least 3 frames) and
   the mean number of observations per vertex.
2. PSDF (the paper's method): the ROBI sample scene (a dot-textured plane z_world = 0 seen by an
   Ensenso-like rig at 160x128), each view given as depth + stereo pattern pair; prints the mesh and
   its distance to the true plane (accuracy, mm), against plain TSDF on the same views.
3. A simulated ROBI scene (binfuse.simulate: Zigzag parts in a low bin, quarter scale), fused from its
   numpy arrays with PSDF, TSDF and TSDF w/ W_thr = 3; prints each mesh's Table-1 metrics
   (binfuse.evaluate_mesh: mean distance, outliers, completeness against the exact ground truth).

Run after `make build` (or `make demo`) from the repository root:
    PYTHONPATH=build/release/python python3 examples/python/fuse_frames.py
"""
import argparse
import json
import pathlib
import sys
import tempfile
import time

import numpy as np

import binfuse

ROOT = pathlib.Path(__file__).resolve().parents[2]


def fuse_7scenes(manifest, frames, voxel_mm):
    sequence = binfuse.open_depth_sequence(manifest)
    frames = min(frames, len(sequence))
    volume = binfuse.TsdfVolume(voxel_mm=voxel_mm, truncation_mm=3 * voxel_mm)
    start = time.perf_counter()
    for i in range(frames):
        _, depth_mm, T_world_camera = sequence.load(i)  # float32 (480, 640) mm, 4x4 mm
        volume.integrate(depth_mm, sequence.camera, T_world_camera)
    seconds = time.perf_counter() - start
    mesh = volume.extract_mesh()
    wthr = volume.extract_mesh(min_weight=3)
    return {
        "frames": frames,
        "voxel_mm": voxel_mm,
        "vertices": int(mesh.num_vertices),
        "triangles": int(mesh.num_triangles),
        "blocks": int(volume.num_blocks),
        "observed_voxels": int(volume.observed_voxels),
        "area_m2": mesh.surface_area() / 1e6,
        "vertices_wthr3": int(wthr.num_vertices),
        "mean_vertex_weight": float(mesh.attributes["weight"].mean()),
        "seconds": seconds,
    }


def fuse_robi(scene_dir, voxel_mm):
    scene = binfuse.read_robi_scene(scene_dir)
    camera = scene.camera
    psdf = binfuse.PsdfVolume(voxel_mm=voxel_mm, truncation_mm=3 * voxel_mm)
    tsdf = binfuse.TsdfVolume(voxel_mm=voxel_mm, truncation_mm=3 * voxel_mm)
    for view in range(len(scene)):
        depth_mm = scene.load_depth(view)
        left, right = scene.load_pattern_pair(view)
        T_world_camera = scene.pose(view)
        # The confidence and pi maps, then the PSDF with them and the geometric sigma.
        confidence, inlier_probability = binfuse.confidence(left, right, depth_mm, scene.rig)
        sigma_mm = binfuse.geometric_sigma(depth_mm, camera)
        psdf.integrate(depth_mm, camera, T_world_camera, sigma_mm=sigma_mm, inlier_probability=inlier_probability)
        tsdf.integrate(depth_mm, camera, T_world_camera)
    result = {"views": len(scene), "voxel_mm": voxel_mm}
    for name, volume in (("psdf", psdf), ("tsdf", tsdf)):
        mesh = volume.extract_mesh()
        z = np.abs(mesh.vertices[:, 2]) if mesh.num_vertices else np.array([np.nan])
        result[name] = {
            "vertices": int(mesh.num_vertices),
            "plane_error_mean_mm": float(z.mean()),
            "plane_error_p95_mm": float(np.percentile(z, 95)),
        }
    return result


def fuse_simulated(out_dir, views, voxel_mm, seed):
    scene_dir = binfuse.simulate(out_dir, object="Zigzag", bin="low", views=views, scale=0.25, seed=seed,
                                 overwrite=True)[0]
    scene = binfuse.read_robi_scene(scene_dir)
    psdf = binfuse.PsdfVolume(voxel_mm=voxel_mm, truncation_mm=3 * voxel_mm)
    tsdf = binfuse.TsdfVolume(voxel_mm=voxel_mm, truncation_mm=3 * voxel_mm)
    for view in range(len(scene)):
        depth_mm = scene.load_depth(view)
        left, right = scene.load_pattern_pair(view)
        psdf.integrate_stereo(depth_mm, left, right, scene.rig, scene.pose(view))  # pi and sigma from the pair
        tsdf.integrate(depth_mm, scene.camera, scene.pose(view))
    result = {"scene": str(scene_dir), "views": len(scene), "voxel_mm": voxel_mm, "seed": seed}
    for name, mesh in (("tsdf", tsdf.extract_mesh()), ("tsdf-wthr", tsdf.extract_mesh(min_weight=3)),
                       ("psdf", psdf.extract_mesh())):
        m = binfuse.evaluate_mesh(scene, mesh)  # Table 1 against the exact meshes of the simulation
        result[name] = {k: m[k] for k in ("mean_distance_mm", "outlier_pct", "completeness_pct", "vertices")}
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--manifest", default=ROOT / "data/manifests/7scenes-frames-150-199.json", type=pathlib.Path)
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--voxel-mm", type=float, default=20.0, help="7-Scenes voxel size")
    parser.add_argument("--robi", default=ROOT.parent / "shared/data/robi-sample/Zigzag/Scene_1", type=pathlib.Path)
    parser.add_argument("--robi-voxel-mm", type=float, default=1.0)
    parser.add_argument("--sim-views", type=int, default=4, help="views of the simulated scene")
    parser.add_argument("--sim-seed", type=int, default=11)
    parser.add_argument("--sim-out", type=pathlib.Path, help="keep the simulated scene here (default: a temporary folder)")
    parser.add_argument("--json", type=pathlib.Path, help="also write the numbers to this file")
    args = parser.parse_args()

    results = {}
    try:
        results["7scenes_tsdf"] = fuse_7scenes(args.manifest, args.frames, args.voxel_mm)
        r = results["7scenes_tsdf"]
        print(f"7-Scenes TSDF: {r['frames']} frames at {r['voxel_mm']:g} mm -> {r['vertices']} vertices, "
              f"{r['triangles']} triangles, {r['area_m2']:.2f} m^2, {r['observed_voxels']} observed voxels; "
              f"W_thr = 3: {r['vertices_wthr3']} vertices; {r['mean_vertex_weight']:.1f} observations per vertex; "
              f"{r['seconds'] / r['frames'] * 1000:.1f} ms per frame")
        results["robi_sample"] = fuse_robi(args.robi, args.robi_voxel_mm)
        r = results["robi_sample"]
        for name in ("psdf", "tsdf"):
            m = r[name]
            print(f"ROBI sample {name.upper()}: {r['views']} views at {r['voxel_mm']:g} mm -> {m['vertices']} vertices, "
                  f"distance to the true plane mean {m['plane_error_mean_mm']:.3f} mm, "
                  f"95th percentile {m['plane_error_p95_mm']:.3f} mm")
        with tempfile.TemporaryDirectory() as tmp:
            results["simulated"] = fuse_simulated(args.sim_out or pathlib.Path(tmp), args.sim_views, 1.0, args.sim_seed)
        r = results["simulated"]
        for name in ("tsdf", "tsdf-wthr", "psdf"):
            m = r[name]
            print(f"Simulated Zigzag low bin {name.upper()}: {r['views']} views at 1 mm -> {m['vertices']} vertices, "
                  f"mean distance {m['mean_distance_mm']:.3f} mm, outliers {m['outlier_pct']:.2f} %, "
                  f"completeness {m['completeness_pct']:.1f} %")
    except binfuse.Error as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
