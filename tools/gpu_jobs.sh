#!/usr/bin/env bash
# One device call (wheels already in /tmp/site): runs side by side, one process each, the JOBS entries
# "name:tool:args" (tools/<tool>.py, which takes --device --wall-limit --pickle --out; args with ',' for ' '),
# e.g. JOBS="m1:taylor_bubble:--spacing,5e-4,--set,surface_gradient_matrix=true". Every run stops itself at
# WALL_LIMIT s of wall time, keeping what it measured. Results: $OUT/logs.txt (each run's last 40 lines) and, for each
# word W of PACK (default: every job's name), the pickles and plots of the jobs whose name starts with W in
# $OUT/jobs_W.tar.gz (a file comes back up to 16 MiB). TESTS: as tools/gpu_sweep9.sh's.
set -uo pipefail
source "$(dirname "$0")/gpu_env.sh"  # install the checkout, R = checkout, cd /tmp
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/logs.txt"
mkdir -p /tmp/runs
pids=()
names=()
for entry in ${JOBS:-}; do
  name=${entry%%:*}
  rest=${entry#*:}
  tool=${rest%%:*}
  args=${rest#*:}
  python3 "$R/tools/$tool.py" --device cuda:0 --wall-limit "${WALL_LIMIT:-420}" ${args//,/ } \
    --pickle "/tmp/runs/$name.pkl" --out "/tmp/runs/$name" > "/tmp/runs/$name.txt" 2>&1 &
  pids+=($!)
  names+=("$name")
done
if [ -n "${TESTS:-}" ]; then
  timeout "${T_TESTS:-300}" python3 -m pytest -q -p no:cacheprovider --import-mode=importlib \
    $(for f in $TESTS; do echo "$R/$f"; done) -k cuda > "$OUT/pytest.log" 2>&1 &
  pids+=($!)
fi
for pid in "${pids[@]}"; do wait "$pid"; done
[ -f "$OUT/pytest.log" ] && tail -4 "$OUT/pytest.log" | tee -a "$OUT/logs.txt"
cd /tmp/runs
for n in "${names[@]}"; do echo "== $n"; grep -v "^ *$" "$n.txt" | tail -40; done >> "$OUT/logs.txt"
for W in ${PACK:-${names[*]}}; do
  ls "$W"* > /dev/null 2>&1 && tar -czf "$OUT/jobs_$W.tar.gz" "$W"* && rm -r "$W"*
done
ls -la "$OUT" >> "$OUT/logs.txt"
cat "$OUT/logs.txt"
