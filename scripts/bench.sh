#!/usr/bin/env bash
# Runs every benchmark executable (Google Benchmark, peers side by side in the same process) and
# writes their JSON to docs/bench/ and the tables to docs/benchmarks.md.
# Usage: scripts/bench.sh <build dir> [benchmark filter regex]
set -euo pipefail
build=${1:-build/release}
filter=${2:-.}
mkdir -p docs/bench
ran=0
for exe in "$build"/bench/bench_*; do
  [ -x "$exe" ] || continue
  name=$(basename "$exe")
  echo "== $name"
  "$exe" --benchmark_filter="$filter" --benchmark_out="docs/bench/$name.json" --benchmark_out_format=json \
         --benchmark_counters_tabular=true
  ran=$((ran + 1))
done
[ "$ran" -gt 0 ] || { echo "error: no benchmark executables in $build/bench (build the 'benchmarks' target)" >&2; exit 2; }
python3 scripts/bench_report.py docs/bench/*.json > docs/benchmarks.md.tmp
mv docs/benchmarks.md.tmp docs/benchmarks.md
echo "wrote docs/benchmarks.md"
