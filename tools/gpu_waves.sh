#!/usr/bin/env bash
# On a lent CUDA machine (wheels of shared/gpu/prepare.sh in /tmp/site): the finer wave-breaking example
# (alone on the GPU, timed), then the breaking-mode sweep with its cases side by side. Results in $OUT.
set -uo pipefail
source "$(dirname "$0")/gpu_env.sh"  # install the checkout, R = checkout, cd /tmp
if [ -n "${EXAMPLE_RESOLUTION:-}" ]; then
  timeout "${EXAMPLE_TIMEOUT:-240}" python3 "$R/examples/wave_breaking.py" --device cuda:0 --resolution "$EXAMPLE_RESOLUTION" \
    --stage-path None --h5 /tmp/wb_fine.h5 2>&1 | tr '\r' '\n' | tail -2 | tee "$OUT/example_fine.txt"
  python3 "$R/tools/plot_breaking.py" /tmp/wb_fine.h5 --out "$OUT/wave_breaking_fine.png" 2>&1 | tail -2
fi
timeout "${SWEEP_TIMEOUT:-420}" python3 -m warp_mps sweep wave_breaking --device cuda:0 --jobs "${JOBS:-9}" \
  --slopes ${SLOPES:-0.05 0.1 0.3} --periods ${PERIODS:-0.8 1.2 1.6} --resolution "${SWEEP_RESOLUTION:-30}" \
  --out "$OUT/sweep" --quiet 2> "$OUT/sweep.err" | tail -3
echo "sweep rc=$?"; grep -c '"slope"' "$OUT/sweep.err"
