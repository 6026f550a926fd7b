#!/usr/bin/env bash
# The figures behind docs/performance.md: the bare-Embree baseline comparison, the scaling
# tables and the server overhead, with the machine and its load. Writes docs/bench/perf_report.md
# and docs/bench/scaling_*.csv. About 10 minutes on the 2-core machine.
#   tests/bench/run_perf_report.sh [BUILD_DIR]     (default: build)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$root/build}"
out="$root/docs/bench"
cmake --build "$build" --parallel 2 --target embree_baseline scaling_bench server_overhead_bench specula
mkdir -p "$out"
report="$out/perf_report.md"
{
  echo "# Performance report"
  echo
  echo "- date: $(date -u +%Y-%m-%dT%H:%MZ), commit $(git -C "$root" rev-parse --short HEAD)"
  echo "- machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, $(free -g | awk '/Mem:/ {print $2}') GiB"
  echo "- load before: $(cut -d' ' -f1-3 /proc/loadavg) (the machine is shared: compare ratios, not absolute times)"
  echo
  echo '## Specula against bare Embree (`embree_baseline`)'
  echo
  echo '```'
  "$build/tests/bench/embree_baseline"
  echo '```'
  echo
  "$build/tests/bench/scaling_bench" --csv "$out"
  echo
  "$build/tests/bench/server_overhead_bench"
  echo
  echo "- load after: $(cut -d' ' -f1-3 /proc/loadavg)"
} | tee "$report"
