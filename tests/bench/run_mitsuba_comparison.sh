#!/usr/bin/env bash
# Specula against Mitsuba 3 on a soft-shadow scene, on this machine, back to back in one run:
#   1. builds speed_vs_error (build-bench/) and runs it on the scene only (2 threads) into
#      docs/bench/mitsuba_comparison_specula[_SCENE].csv; this also renders and caches the reference
#      docs/bench/reference/SCENE.exr if it is missing or stale;
#   2. runs tests/bench/mitsuba_soft_shadows.py (2 threads) against the same reference into
#      docs/bench/mitsuba_SCENE.csv, then prints the time ratio at equal error.
# SCENE is soft_shadows (160x120, every configuration) or soft_shadows_large (512x384: Specula's
# sobol fixed and adaptive with each direct-light estimator, Mitsuba's independent and
# multijitter samplers, 128 spp at most, so that the run takes minutes, not an hour).
# Not run by CI. Mitsuba comes from PyPI into a venv (default /tmp/mitsuba-venv).
# Usage: tests/bench/run_mitsuba_comparison.sh [--reps N]   (env: SCENE, VENV, THREADS, BUILD)
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=${VENV:-/tmp/mitsuba-venv}
THREADS=${THREADS:-2}
BUILD=${BUILD:-build-bench}
REPS=3
SCENE=${SCENE:-soft_shadows}
case "$SCENE" in
  soft_shadows)
    SPECULA_CSV=docs/bench/mitsuba_comparison_specula.csv
    SPECULA_ARGS=()
    MITSUBA_ARGS=() ;;
  soft_shadows_large)
    SPECULA_CSV=docs/bench/mitsuba_comparison_specula_large.csv
    # Targets looser than the default's 0.2 too: with the closed-form estimators 0.2 already ends
    # below 2.6%, so time to 5% was only a bound.
    SPECULA_ARGS=(--samplers sobol --estimators sampled,ratio,control_variate --max-spp 128
                  --targets 0.8,0.4,0.2,0.1,0.05,0.03,0.02,0.014,0.01)
    MITSUBA_ARGS=(--samplers independent,multijitter --max-spp 128 --validate-spp 1024) ;;
  *) echo "run_mitsuba_comparison: unknown SCENE $SCENE" >&2; exit 2 ;;
esac
if [[ "${1:-}" == "--reps" ]]; then REPS=$2; fi

if [[ ! -x "$VENV/bin/python" ]] || ! "$VENV/bin/python" -c 'import mitsuba, numpy' 2>/dev/null; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install --quiet mitsuba numpy matplotlib
fi
cmake -S . -B "$BUILD" -G Ninja >/dev/null
ninja -j2 -C "$BUILD" speed_vs_error

echo "== Specula ($SCENE, $THREADS threads) =="
"$BUILD/tests/bench/speed_vs_error" --scenes "$SCENE" --threads "$THREADS" --reps "$REPS" \
  --csv "$SPECULA_CSV" "${SPECULA_ARGS[@]}"
echo
echo "== Mitsuba ($SCENE, $THREADS threads) =="
"$VENV/bin/python" tests/bench/mitsuba_soft_shadows.py --threads "$THREADS" --reps "$REPS" \
  --scene "tests/bench/scenes/$SCENE.json" --reference "docs/bench/reference/$SCENE.exr" \
  --csv "docs/bench/mitsuba_$SCENE.csv" --specula-csv "$SPECULA_CSV" "${MITSUBA_ARGS[@]}"
