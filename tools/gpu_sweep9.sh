#!/usr/bin/env bash
# One device call (issue 9, items 5 and 6; wheels already in /tmp/site): runs side by side, one process each,
#   the nucleate boiling scene at each wall temperature of WALLS (tools/boiling_run.py, l0 = SPACING, to END s,
#   further arguments in BOIL_ARGS, e.g. "--contact-angle 20"),
#   and each bubble rise of RISES (tools/bubble_rise.py; entries "name:args", args with ',' for ' ').
# Every run stops itself at WALL_LIMIT s of wall time, keeping what it measured; results come back as
# $OUT/boil<T>.pkl.gz (one per wall temperature), $OUT/rise.tar.gz (pickles and plots of the rises; for each word W
# of RISE_PACK, e.g. "s n", the rises whose name starts with W in $OUT/rise_W.tar.gz instead, as a file comes back up
# to 16 MiB), $OUT/logs.txt. TESTS (test files of the checkout, e.g. "tests/test_velocity_filter.py"): their cuda
# variants, side by side with the runs, log in $OUT/pytest.log.
set -uo pipefail
source "$(dirname "$0")/gpu_env.sh"  # install the checkout, R = checkout, cd /tmp
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/logs.txt"
mkdir -p /tmp/runs
pids=()
for T in ${WALLS:-108 110 112}; do
  python3 "$R/tools/boiling_run.py" --device cuda:0 --wall "$T" --spacing "${SPACING:-5e-5}" --end-time "${END:-0.08}" \
    --frame-dt "${FRAME_DT:-2.5e-3}" --wall-limit "${WALL_LIMIT:-420}" ${BOIL_ARGS:-} --out "/tmp/runs/boil$T.pkl" \
    > "/tmp/runs/boil$T.txt" 2>&1 &
  pids+=($!)
done
for entry in ${RISES:-}; do
  name=${entry%%:*}
  args=${entry#*:}
  python3 "$R/tools/bubble_rise.py" --device cuda:0 --wall-limit "${WALL_LIMIT:-420}" ${args//,/ } \
    --pickle "/tmp/runs/rise_$name.pkl" --out "/tmp/runs/rise_$name" > "/tmp/runs/rise_$name.txt" 2>&1 &
  pids+=($!)
done
if [ -n "${TESTS:-}" ]; then  # side by side with the runs
  timeout "${T_TESTS:-300}" python3 -m pytest -q -p no:cacheprovider --import-mode=importlib \
    $(for f in $TESTS; do echo "$R/$f"; done) -k cuda > "$OUT/pytest.log" 2>&1 &
  pids+=($!)
fi
for pid in "${pids[@]}"; do wait "$pid"; done
[ -f "$OUT/pytest.log" ] && tail -4 "$OUT/pytest.log" | tee -a "$OUT/logs.txt"
cd /tmp/runs
for f in boil*.txt rise_*.txt; do [ -f "$f" ] && { echo "== $f"; grep -v "^ *$" "$f" | tail -40; }; done >> "$OUT/logs.txt"
for f in boil*.pkl; do [ -f "$f" ] && gzip -c "$f" > "$OUT/$f.gz"; done
for W in ${RISE_PACK:-}; do
  ls rise_"$W"* > /dev/null 2>&1 && tar -czf "$OUT/rise_$W.tar.gz" rise_"$W"* && rm -r rise_"$W"*
done
ls rise_* > /dev/null 2>&1 && tar -czf "$OUT/rise.tar.gz" rise_*
ls -la "$OUT" >> "$OUT/logs.txt"
cat "$OUT/logs.txt"
