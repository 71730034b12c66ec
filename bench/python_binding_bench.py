#!/usr/bin/python3
"""What calling through Python adds to integrating a 1280 x 1024 view (issue 14, Performance: at most 5 %).

The same fusion from C++ and from Python, side by side in one run, on the same frames:
  C++     build/<preset>/bench/python_binding_bench (Google Benchmark): fusion::integrate over the
          frames as binfuse.TsdfVolume.integrate runs it, and build_observation + validate +
          integrate as binfuse.PsdfVolume.integrate runs it;
  Python  binfuse.TsdfVolume / PsdfVolume(voxel_mm=0.5, truncation_mm=1.5).integrate(depth, camera, T, ...)
          over the same numpy frames (loaded before the clock starts).
The frames: `binfuse analytic-scene --scale 1` (the analytic bin at 1280 x 1024, Ensenso rig), read by
io::open_depth_sequence on both sides. One iteration fuses every frame into a fresh volume. The two
sides alternate for --rounds rounds (C++ then Python), so that a change of machine load hits both;
the medians over rounds are compared. Writes --json (docs/bench/python_binding.json); scripts/
bench_report.py turns it into the docs/benchmarks.md rows.

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_binding_bench.py \\
        --build build/release --work out/bench/python-binding --json docs/bench/python_binding.json
"""
import argparse
import datetime
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time

VOXEL_MM, TRUNCATION_MM = 0.5, 1.5


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default="build/release")
    p.add_argument("--work", required=True, help="folder for the frames")
    p.add_argument("--json", required=True)
    p.add_argument("--views", type=int, default=6)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--min-time", type=float, default=1.0, help="seconds per side and round")
    p.add_argument("--note", default="", help="the run's conditions, printed under the table (e.g. what else ran)")
    return p.parse_args()


def cxx_round(exe, frames, min_time):
    """ms per iteration of each C++ benchmark (Google Benchmark JSON)."""
    out = subprocess.run([str(exe), f"--benchmark_min_time={min_time}", "--benchmark_format=json"],
                         env={**os.environ, "BINFUSE_BENCH_FRAMES": str(frames)}, check=True, capture_output=True,
                         text=True).stdout
    runs = json.loads(out)["benchmarks"]
    for r in runs:
        if r.get("error_occurred"):
            sys.exit(f"error: {r['name']}: {r.get('error_message')}")
    unit = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
    times = {r["name"].split("/")[0]: r["real_time"] * unit[r["time_unit"]] for r in runs}
    times.update({r["name"].split("/")[0] + "_blocks": int(r["blocks"]) for r in runs})
    return times


def python_round(binfuse, camera, frames, sigma, pi, min_time):
    """ms per iteration of the same loops from Python (at least min_time s and 2 iterations each)."""
    # As in the C++ loop, each volume is created, filled and freed inside the timed iteration (the
    # next one then starts from the same heap state on both sides).
    def tsdf():
        volume = binfuse.TsdfVolume(voxel_mm=VOXEL_MM, truncation_mm=TRUNCATION_MM)
        for depth, T in frames:
            volume.integrate(depth, camera, T)
        return volume.num_blocks

    def psdf():
        volume = binfuse.PsdfVolume(voxel_mm=VOXEL_MM, truncation_mm=TRUNCATION_MM)
        for depth, T in frames:
            volume.integrate(depth, camera, T, sigma_mm=sigma, inlier_probability=pi)
        return volume.num_blocks

    result = {}
    for name, fn in (("BM_Integrate_cxx_tsdf", tsdf), ("BM_Integrate_cxx_psdf", psdf)):
        fn()  # warm-up, as Google Benchmark's first estimate
        times = []
        start = time.perf_counter()
        while len(times) < 2 or time.perf_counter() - start < min_time:
            t0 = time.perf_counter()
            blocks = fn()
            times.append(time.perf_counter() - t0)
        result[name] = 1e3 * sum(times) / len(times)
        result[name + "_blocks"] = blocks
    return result


def main():
    args = parse_args()
    build = pathlib.Path(args.build)
    exe = build / "bench" / "python_binding_bench"
    binary = build / "bin" / "binfuse"
    for path, what in ((exe, "the benchmarks target"), (binary, "binfuse")):
        if not path.exists():
            sys.exit(f"error: {path} is missing (build {what})")
    import numpy as np
    import binfuse

    work = pathlib.Path(args.work)
    subprocess.run([str(binary), "analytic-scene", "--out", str(work), "--views", str(args.views), "--scale", "1",
                    "--overwrite"], check=True, capture_output=True)
    scene = work / "Analytic" / "Scene_1"
    sequence = binfuse.open_depth_sequence(scene)
    camera = sequence.camera
    frames = [sequence.load(i)[1:] for i in range(len(sequence))]
    assert (camera.width, camera.height) == (1280, 1024), camera
    sigma = np.full((camera.height, camera.width), 0.3, np.float32)
    pi = np.full((camera.height, camera.width), 0.8, np.float32)

    rounds = []
    for _ in range(args.rounds):
        cxx = cxx_round(exe, scene, args.min_time)
        py = python_round(binfuse, camera, frames, sigma, pi, args.min_time)
        for key in (k for k in py if k.endswith("_blocks")):
            # The same fusion on both sides: the same voxel blocks.
            if py[key] != cxx[key]:
                sys.exit(f"error: {key[:-7]}: Python fused {py[key]} blocks, C++ {cxx[key]}")
        rounds.append({"cxx_ms": {k: v for k, v in cxx.items() if not k.endswith("_blocks")},
                       "python_ms": {k: v for k, v in py.items() if not k.endswith("_blocks")},
                       "blocks": {k[:-7]: v for k, v in py.items() if k.endswith("_blocks")}})
    rows = []
    for name, method in (("BM_Integrate_cxx_tsdf", "tsdf"), ("BM_Integrate_cxx_psdf", "psdf")):
        cxx = statistics.median(r["cxx_ms"][name] for r in rounds) / len(frames)
        py = statistics.median(r["python_ms"][name] for r in rounds) / len(frames)
        rows.append({"method": method, "cxx_ms_per_view": cxx, "python_ms_per_view": py,
                     "overhead_pct": 100.0 * (py - cxx) / cxx, "limit_pct": 5.0})
    out = {"format": "binfuse-python-binding", "frames": str(scene), "views": len(frames),
           "image": f"{camera.width}x{camera.height}", "voxel_mm": VOXEL_MM, "truncation_mm": TRUNCATION_MM,
           "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
           "num_cpus": os.cpu_count(), "load_avg": list(os.getloadavg()), "python": sys.version.split()[0],
           "note": args.note,
           "rows": rows, "rounds": rounds}
    pathlib.Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    pathlib.Path(args.json).write_text(json.dumps(out, indent=1) + "\n")
    for r in rows:
        print(f"{r['method']}: C++ {r['cxx_ms_per_view']:.1f} ms/view, Python {r['python_ms_per_view']:.1f} ms/view, "
              f"overhead {r['overhead_pct']:+.1f} % (limit {r['limit_pct']:.0f} %)")


if __name__ == "__main__":
    main()
