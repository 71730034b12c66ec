#!/usr/bin/env bash
# Runs every benchmark executable (Google Benchmark, peers side by side in the same process) and
# writes their JSON to docs/bench/ and the tables to docs/benchmarks.md.
# Usage: scripts/bench.sh <build dir> [benchmark filter regex | whole_run]
set -euo pipefail
build=${1:-build/release}
filter=${2:-.}
mkdir -p docs/bench
ran=0
# Filter "whole_run" or "python_binding": only that row below (the Google Benchmark JSON stays as it is).
for exe in "$build"/bench/bench_*; do
  case "$filter" in whole_run | python_binding) ran=1; break ;; esac
  [ -x "$exe" ] || continue
  name=$(basename "$exe")
  echo "== $name"
  "$exe" --benchmark_filter="$filter" --benchmark_out="docs/bench/$name.json" --benchmark_out_format=json \
         --benchmark_counters_tabular=true
  ran=$((ran + 1))
done
[ "$ran" -gt 0 ] || { echo "error: no benchmark executables in $build/bench (build the 'benchmarks' target)" >&2; exit 2; }

# Whole run as a user sees it (issue 13 item 6): `binfuse fuse` as one process (read, integrate,
# extract, write) against Open3D 0.16's VoxelBlockGrid driven from Python (bench/open3d_python_fuse.py,
# Debian's python3-open3d + python3-opencv: /usr/bin/python3, not a python3 from PATH), on the same
# frames, voxel, truncation and block size, both on all cores; hyperfine, 1 warm-up + 5 runs each,
# medians compared by scripts/bench_report.py.
if [[ "$filter" == "." || "whole_run" =~ $filter ]]; then
  manifest=data/manifests/7scenes-frames-150-199.json
  work=out/bench/whole-run
  mkdir -p "$work"
  if ! command -v hyperfine > /dev/null; then
    echo "error: hyperfine is missing (scripts/install-deps.sh --bench installs it)" >&2; exit 2
  fi
  if ! /usr/bin/python3 -c 'import open3d, cv2' 2> /dev/null; then
    echo "error: /usr/bin/python3 cannot import open3d and cv2 (scripts/install-deps.sh --bench installs python3-open3d python3-opencv)" >&2
    exit 2
  fi
  echo "== whole run: binfuse fuse vs the Open3D Python loop ($manifest)"
  fuse_args="--voxel-mm 10 --truncation-mm 30"
  hyperfine --warmup 1 --runs 5 --export-json "$work/hyperfine.json" \
    -n "binfuse fuse" "$build/bin/binfuse fuse $manifest $fuse_args --out $work/binfuse.ply" \
    -n "Open3D Python" "/usr/bin/python3 bench/open3d_python_fuse.py $manifest $fuse_args --out $work/open3d.ply --json $work/open3d_phases.json"
  "$build/bin/binfuse" fuse "$manifest" $fuse_args --out "$work/binfuse.ply" 2> "$work/binfuse_summary.txt"
  python3 - "$work" "$manifest" "$fuse_args" > docs/bench/whole_run.json <<'PY'
import json, os, sys
work, manifest, args = sys.argv[1:4]
runs = json.load(open(os.path.join(work, "hyperfine.json")))["results"]
summary = open(os.path.join(work, "binfuse_summary.txt")).read().strip().splitlines()
print(json.dumps({
    "format": "binfuse-whole-run", "manifest": manifest, "fuse_args": args,
    "date": __import__("datetime").datetime.now().astimezone().isoformat(timespec="seconds"),
    "num_cpus": os.cpu_count(), "load_avg": list(os.getloadavg()),
    "results": [{k: r[k] for k in ("command", "median", "mean", "stddev", "min", "max", "times")} for r in runs],
    "binfuse_summary": summary[-1] if summary else "",
    "open3d_phases": json.load(open(os.path.join(work, "open3d_phases.json"))),
}, indent=1))
PY
fi
# Python binding (issue 14, Performance): the same push-style integration of 1280x1024 views from
# C++ (build/<preset>/bench/python_binding_bench) and from Python (binfuse.TsdfVolume / PsdfVolume),
# alternating in one run on the same frames; bench/python_binding_bench.py compares the medians.
if [[ "$filter" == "." || "python_binding" =~ $filter ]]; then
  echo "== python binding: the same integration from C++ and from Python"
  PYTHONPATH="$build/python" /usr/bin/python3 bench/python_binding_bench.py --build "$build" \
    --work out/bench/python-binding --json docs/bench/python_binding.json
fi
python3 scripts/bench_report.py docs/bench/*.json > docs/benchmarks.md.tmp
mv docs/benchmarks.md.tmp docs/benchmarks.md
echo "wrote docs/benchmarks.md"
