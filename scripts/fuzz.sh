#!/usr/bin/env bash
# make fuzz: builds the libFuzzer harnesses of fuzz/ (preset fuzz: clang 14, ASan + UBSan) and runs
# each from its seed corpus (fuzz/corpus/<name>, kept in the repository) plus what earlier runs
# found (out/fuzz/corpus/<name>), for FUZZ_RUNS executions or FUZZ_SECONDS seconds, whichever comes
# first. Crash / leak / timeout inputs go to out/fuzz/crashes/<name>-*; replay one with
# build/release/fuzz/fuzz_replay <name> <file>. Writes out/fuzz/summary.md (executions, coverage,
# corpus, findings per harness). FUZZ_ONLY=name1,name2 runs only those.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${FUZZ_RUNS:-1000000}
SECONDS_PER=${FUZZ_SECONDS:-600}
JOBS=${JOBS:-$(nproc)}
cmake --preset fuzz > /dev/null
targets=()
for h in fuzz/*_fuzz.cpp; do targets+=("$(basename "$h" _fuzz.cpp)_fuzzer"); done
cmake --build --preset fuzz -j "$JOBS" --target "${targets[@]}"
out=out/fuzz
mkdir -p "$out/crashes"
summary="$out/summary.md"
{
  echo "| harness | executions | seconds | exec/s | edges (cov) | features (ft) | corpus | findings |"
  echo "|---|---|---|---|---|---|---|---|"
} > "$summary.tmp"
status=0
for exe in build/fuzz/fuzz/*_fuzzer; do
  name=$(basename "$exe" _fuzzer)
  if [[ -n "${FUZZ_ONLY:-}" && ",$FUZZ_ONLY," != *",$name,"* ]]; then continue; fi
  mkdir -p "$out/corpus/$name"
  log="$out/$name.log"
  touch "$out/.stamp"
  start=$(date +%s)
  set +e
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$exe" -runs="$RUNS" -max_total_time="$SECONDS_PER" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$out/crashes/$name-" "$out/corpus/$name" "fuzz/corpus/$name" > "$log" 2>&1
  rc=$?
  set -e
  took=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(echo "$last" | grep -o 'cov: [0-9]*' | grep -o '[0-9]*' || true)
  ft=$(echo "$last" | grep -o 'ft: [0-9]*' | grep -o '[0-9]*' || true)
  corp=$(echo "$last" | grep -o 'corp: [0-9]*' | grep -o '[0-9]*' || true)
  findings=$(find "$out/crashes" -name "$name-*" -newer "$out/.stamp" | wc -l)  # of this run
  [[ $rc -ne 0 ]] && status=1
  echo "| $name | ${execs:-?} | $took | ${rate:-?} | ${cov:-?} | ${ft:-?} | ${corp:-?} | $findings$([[ $rc -ne 0 ]] && echo " (exit $rc, see $log)") |" >> "$summary.tmp"
  echo "fuzz: $name: ${execs:-?} executions in ${took}s, cov ${cov:-?}, findings $findings"
done
mv "$summary.tmp" "$summary"
cat "$summary"
exit $status
