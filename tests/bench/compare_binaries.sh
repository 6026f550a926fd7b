#!/usr/bin/env bash
# Two builds of embree_soft_shadow_baseline, one variant, side by side: short runs alternating
# A B / B A, and the median of the pairwise ratios B / A of rays per second (process CPU time).
# On a machine whose speed drifts by tens of percent over minutes (docs/performance.md, "Soft
# shadows") only pairs run seconds apart compare; run A against itself first to see the noise.
#   tests/bench/compare_binaries.sh OLD NEW [PAIRS] [VARIANT] [SCENE]
#   SPP=4 tests/bench/compare_binaries.sh /tmp/old/embree_soft_shadow_baseline build/tests/bench/embree_soft_shadow_baseline 31 2
# VARIANT is SPECULA_BENCH_ONLY's: 0 the baseline (packets), 2 Specula with area sampling, 3 with
# solid angle. Defaults: 31 pairs, variant 2, tests/bench/scenes/soft_shadows_large.json, SPP 4.
set -euo pipefail
old=$1 new=$2 pairs=${3:-31} variant=${4:-2}
scene=${5:-$(dirname "$0")/scenes/soft_shadows_large.json}
run() {
  SPECULA_BENCH_ONLY=$variant "$1" --threads 1 --reps 1 --spp "${SPP:-4}" "$scene" 2>&1 |
    sed -n 's/.*(wall), \([0-9.]*\) (CPU).*/\1/p'
}
ratios=()
for ((i = 1; i <= pairs; ++i)); do
  if ((i % 2)); then a=$(run "$old"); b=$(run "$new"); else b=$(run "$new"); a=$(run "$old"); fi
  ratios+=("$(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.4f", b / a }')")
done
printf '%s\n' "${ratios[@]}" | sort -g | awk -v n="$pairs" '
  { r[NR] = $1 }
  END { printf "new / old, Mrays/s (CPU), median of %d pairs: %.3f (quartiles %.3f, %.3f; range %.3f-%.3f)\n",
        n, r[int((n + 1) / 2)], r[int((n + 3) / 4)], r[int((3 * n + 1) / 4)], r[1], r[n] }'
