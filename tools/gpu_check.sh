#!/usr/bin/env bash
# On a lent CUDA machine (after the wheels of shared/gpu/prepare.sh are installed in /tmp/site):
# install this checkout, run the test suite with the cuda:0 device, time dam breaks. Results in $OUT.
set -uo pipefail
source "$(dirname "$0")/gpu_env.sh"  # install the checkout, R = checkout, cd /tmp
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv | tee "$OUT/gpu.txt"
python3 -c "import warp as wp; wp.init(); print(wp.__version__, wp.get_cuda_devices())" 2>&1 | tee -a "$OUT/gpu.txt"
if [ "${SKIP_TESTS:-0}" != 1 ]; then
  python3 -m pytest -q -p no:cacheprovider --import-mode=importlib "$R/tests" 2>&1 | tee "$OUT/pytest.log" | tail -15
fi
# RUNS: space-separated dim:resolution pairs
for spec in ${RUNS:-2:40 2:100 2:200 3:20}; do
  set -- ${spec/:/ }
  python3 "$R/tools/time_dam_break.py" --device cuda:0 --dim "$1" --resolution "$2" --assets "$R/assets" \
    ${END_TIME:+--end-time $END_TIME} 2>&1 | tail -3 | tee -a "$OUT/timing.jsonl"
done
