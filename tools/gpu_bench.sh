#!/usr/bin/env bash
# On a lent CUDA machine (wheels of shared/gpu/prepare.sh in /tmp/site): install this checkout, run the
# cuda-parametrised tests, then the stage benchmark over sizes. Results in $OUT.
set -uo pipefail
export PYTHONPATH=/tmp/site PYTHONUNBUFFERED=1 OPENBLAS_NUM_THREADS=1
python3 -m pip install -q --no-index --no-deps --no-build-isolation --upgrade --target /tmp/site . || exit 1
R=$PWD
cd /tmp
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv | tee "$OUT/gpu.txt"
if [ "${SKIP_TESTS:-0}" != 1 ]; then
  python3 -m pytest -q -p no:cacheprovider --import-mode=importlib "$R/tests" -k "${TEST_FILTER:-cuda}" 2>&1 | tee "$OUT/pytest.log" | tail -8
fi
# BENCH: semicolon-separated "dim:count count ..." groups
IFS=';' read -ra groups <<< "${BENCH:-2:10000 100000}"
for g in "${groups[@]}"; do
  dim=${g%%:*}; counts=${g#*:}
  timeout "${BENCH_TIMEOUT:-400}" python3 -m warp_mps bench --device cuda:0 --dim "$dim" --particle-count $counts \
    --repeat "${REPEAT:-5}" --quiet --json "$OUT/bench_${dim}d.json" > "$OUT/bench_${dim}d.md" 2> "$OUT/bench_${dim}d.err"
  echo "bench ${dim}D rc=$?"; tail -3 "$OUT/bench_${dim}d.err"
done
