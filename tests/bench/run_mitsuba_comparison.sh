#!/usr/bin/env bash
# Specula against Mitsuba 3 on the soft-shadow scene, on this machine, back to back in one run:
#   1. builds speed_vs_error (build-bench/) and runs it on soft_shadows only (2 threads) into
#      docs/bench/mitsuba_comparison_specula.csv; this also renders and caches the reference
#      docs/bench/reference/soft_shadows.exr if it is missing or stale;
#   2. runs tests/bench/mitsuba_soft_shadows.py (2 threads) against the same reference into
#      docs/bench/mitsuba_soft_shadows.csv, then prints the time ratio at equal error.
# Not run by CI. Mitsuba comes from PyPI into a venv (default /tmp/mitsuba-venv).
# Usage: tests/bench/run_mitsuba_comparison.sh [--reps N]   (env: VENV, THREADS, BUILD)
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=${VENV:-/tmp/mitsuba-venv}
THREADS=${THREADS:-2}
BUILD=${BUILD:-build-bench}
REPS=3
if [[ "${1:-}" == "--reps" ]]; then REPS=$2; fi

if [[ ! -x "$VENV/bin/python" ]] || ! "$VENV/bin/python" -c 'import mitsuba, numpy' 2>/dev/null; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install --quiet mitsuba numpy matplotlib
fi
cmake -S . -B "$BUILD" -G Ninja >/dev/null
ninja -j2 -C "$BUILD" speed_vs_error

echo "== Specula ($THREADS threads) =="
"$BUILD/tests/bench/speed_vs_error" --scenes soft_shadows --threads "$THREADS" --reps "$REPS" \
  --csv docs/bench/mitsuba_comparison_specula.csv
echo
echo "== Mitsuba ($THREADS threads) =="
"$VENV/bin/python" tests/bench/mitsuba_soft_shadows.py --threads "$THREADS" --reps "$REPS" \
  --reference docs/bench/reference/soft_shadows.exr --csv docs/bench/mitsuba_soft_shadows.csv \
  --specula-csv docs/bench/mitsuba_comparison_specula.csv
