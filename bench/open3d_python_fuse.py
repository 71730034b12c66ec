#!/usr/bin/python3
"""The Open3D peer of `binfuse fuse` as a user would write it: Open3D 0.16's tensor VoxelBlockGrid
driven from Python (Debian's python3-open3d and python3-opencv), the loop of Open3D's own
integration tutorial (compute_unique_block_coordinates + integrate per frame, then
extract_triangle_mesh), on the frames of a binfuse frame manifest (docs/data-format.md).

    /usr/bin/python3 bench/open3d_python_fuse.py MANIFEST --voxel-mm 10 --truncation-mm 30 --out X.ply
        [--data-root DIR] [--block-size 8] [--depth-dtype uint16|float32] [--threads N] [--json T.json]

Units are mm throughout (depth_scale = 1 for uint16 mm depth, float mm depth likewise), as
binfuse uses them; trunc_voxel_multiplier = truncation / voxel. Depth values listed in the
manifest's invalid_raw_values (and outside [depth_min_mm, depth_max_mm]) are set to 0 first,
exactly as binfuse's reader does. The timings of the phases (read, integrate, extract, write) go
to --json; scripts/bench.sh times the whole process from outside.
"""
import argparse
import json
import os
import sys
import time


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("manifest")
    p.add_argument("--data-root")
    p.add_argument("--voxel-mm", type=float, required=True)
    p.add_argument("--truncation-mm", type=float, required=True)
    p.add_argument("--block-size", type=int, default=8)
    p.add_argument("--block-count", type=int, default=40000,
                   help="initial hash-map capacity (Open3D grows it when full)")
    p.add_argument("--depth-dtype", choices=("uint16", "float32"), default="uint16")
    p.add_argument("--weight-threshold", type=float, default=1.0)
    p.add_argument("--threads", type=int, default=0, help="OpenMP threads (0: Open3D's default, all cores)")
    p.add_argument("--out", required=True)
    p.add_argument("--json")
    return p.parse_args()


def main():
    args = parse_args()
    if args.threads > 0:
        # Must be set before Open3D's OpenMP runtime starts.
        os.environ["OMP_NUM_THREADS"] = str(args.threads)
    t_start = time.perf_counter()
    import cv2
    import numpy as np
    import open3d as o3d
    import open3d.core as o3c
    t_import = time.perf_counter()

    with open(args.manifest) as f:
        manifest = json.load(f)
    if manifest.get("format") != "binfuse-frame-manifest":
        sys.exit(f"error: {args.manifest} is not a binfuse frame manifest")
    root = args.data_root or os.path.join(os.path.dirname(os.path.abspath(args.manifest)), manifest["root"])
    cam = manifest["camera"]
    scale = float(manifest.get("depth_scale_mm_per_unit", 1.0))
    if scale != 1.0 and args.depth_dtype == "uint16":
        sys.exit("error: --depth-dtype uint16 needs depth in mm (depth_scale_mm_per_unit 1)")
    depth_min = float(manifest.get("depth_min_mm", 0.0))
    depth_max = float(manifest.get("depth_max_mm", 1e6))
    invalid = manifest.get("invalid_raw_values", [])
    pose_in_m = manifest.get("pose_unit", "mm") == "m"
    if manifest.get("pose_convention", "T_world_camera") != "T_world_camera":
        sys.exit("error: only pose_convention T_world_camera is supported")

    intrinsic = o3c.Tensor([[cam["fx"], 0, cam["cx"]], [0, cam["fy"], cam["cy"]], [0, 0, 1]], o3c.float64)
    device = o3c.Device("CPU:0")
    vbg = o3d.t.geometry.VoxelBlockGrid(
        attr_names=("tsdf", "weight"), attr_dtypes=(o3c.float32, o3c.float32), attr_channels=((1), (1)),
        voxel_size=args.voxel_mm, block_resolution=args.block_size, block_count=args.block_count, device=device)
    multiplier = args.truncation_mm / args.voxel_mm

    t_read = t_integrate = 0.0
    for frame in manifest["frames"]:
        t0 = time.perf_counter()
        raw = cv2.imread(os.path.join(root, frame["depth"]), cv2.IMREAD_UNCHANGED)
        if raw is None:
            sys.exit(f"error: cannot read {frame['depth']}")
        bad = raw == 0
        for v in invalid:
            bad |= raw == v
        if args.depth_dtype == "uint16":
            depth_np = raw.astype(np.uint16, copy=False)
            bad |= (depth_np < depth_min) | (depth_np > depth_max)
        else:
            depth_np = raw.astype(np.float32) * np.float32(scale)
            bad |= (depth_np < depth_min) | (depth_np > depth_max)
        depth_np[bad] = 0
        pose = np.loadtxt(os.path.join(root, frame["pose"])).reshape(4, 4)
        if pose_in_m:
            pose[:3, 3] *= 1000.0
        extrinsic = o3c.Tensor(np.linalg.inv(pose), o3c.float64)  # T_camera_world
        depth = o3d.t.geometry.Image(o3c.Tensor(np.ascontiguousarray(depth_np)))
        t1 = time.perf_counter()
        coords = vbg.compute_unique_block_coordinates(depth, intrinsic, extrinsic, 1.0, depth_max, multiplier)
        vbg.integrate(coords, depth, intrinsic, extrinsic, 1.0, depth_max, multiplier)
        t2 = time.perf_counter()
        t_read += t1 - t0
        t_integrate += t2 - t1

    t0 = time.perf_counter()
    mesh = vbg.extract_triangle_mesh(args.weight_threshold)
    t1 = time.perf_counter()
    o3d.t.io.write_triangle_mesh(args.out, mesh, write_ascii=False)
    t2 = time.perf_counter()
    result = {
        "frames": len(manifest["frames"]),
        "blocks": int(vbg.hashmap().size()),
        "vertices": int(mesh.vertex.positions.shape[0]),
        "triangles": int(mesh.triangle.indices.shape[0]),
        "depth_dtype": args.depth_dtype,
        "omp_num_threads": os.environ.get("OMP_NUM_THREADS", ""),
        "import_s": t_import - t_start,
        "read_s": t_read,
        "integrate_s": t_integrate,
        "integrate_ms_per_frame": 1000.0 * t_integrate / max(1, len(manifest["frames"])),
        "extract_s": t1 - t0,
        "write_s": t2 - t1,
        "total_in_script_s": t2 - t_start,
    }
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
