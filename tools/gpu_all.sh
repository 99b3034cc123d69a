#!/usr/bin/env bash
# One device call (wheels of shared/gpu/prepare.sh already in /tmp/site): the cuda tests named by
# TEST_FILTER, the 2D stage benchmark (BENCH2), the finer wave example, the 3D benchmark (BENCH3), each
# under its own time limit so a slow part cannot starve the next. Results in $OUT (8 files).
set -uo pipefail
source "$(dirname "$0")/gpu_env.sh"  # install the checkout, R = checkout, cd /tmp
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv | tee "$OUT/gpu.txt"
timeout "${T_TESTS:-120}" python3 -m pytest -q -p no:cacheprovider --import-mode=importlib "$R/tests" \
  -k "${TEST_FILTER:-cuda and (determinism or float64 or graph_modes)}" 2>&1 | tee "$OUT/pytest.log" | tail -4
bench() {  # dim counts timeout
  timeout "$3" python3 -m warp_mps bench --device cuda:0 --dim "$1" --particle-count $2 --repeat "${REPEAT:-5}" \
    --quiet --json "$OUT/bench_$1d.json" > "$OUT/bench_$1d.md" 2>&1
  echo "bench $1D rc=$?"; grep -E "particles\*\*|bandwidth" "$OUT/bench_$1d.md" | head -6
}
bench 2 "${BENCH2:-100000 1000000 4000000}" "${T_BENCH2:-240}"
if [ -n "${EXAMPLE_RESOLUTION:-30}" ]; then
  timeout "${T_EXAMPLE:-150}" python3 "$R/examples/wave_breaking.py" --device cuda:0 --resolution "${EXAMPLE_RESOLUTION:-30}" \
    --stage-path None --h5 /tmp/wb_fine.h5 2>&1 | tr '\r' '\n' | tail -2 | tee "$OUT/example_fine.txt"
  timeout 60 python3 "$R/tools/plot_breaking.py" /tmp/wb_fine.h5 --out "$OUT/wave_breaking_fine.png" 2>&1 | tail -2
fi
bench 3 "${BENCH3:-1000000}" "${T_BENCH3:-120}"
