#!/usr/bin/env bash
# One device call (issue 9, item 6; wheels already in /tmp/site): the nucleate boiling scene's runs of BOILS side by
# side, one process each (tools/boiling_run.py --device cuda:0; entries "name:args", args with ',' for ' ', e.g.
# "c108:--wall,108,--spacing,1e-4,--set,clamp_interior_negative_pressure=true"). Each stops itself at WALL_LIMIT s
# of wall time, keeping what it measured. Results: for each word W of PACK (e.g. "ca cb"), the pickles whose name
# starts with W in one $OUT/boil_W.tar.gz (a file comes back up to 16 MiB), every other pickle as
# $OUT/boil_<name>.pkl.gz (8 files come back at most), and $OUT/logs.txt. TESTS (test files of the checkout, e.g.
# "tests/test_velocity_filter.py"): their cuda variants, side by side with the runs, log in $OUT/pytest.log.
set -uo pipefail
source "$(dirname "$0")/gpu_env.sh"  # install the checkout, R = checkout, cd /tmp
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/logs.txt"
mkdir -p /tmp/runs
pids=()
for entry in ${BOILS:?}; do
  name=${entry%%:*}
  args=${entry#*:}
  python3 "$R/tools/boiling_run.py" --device cuda:0 --wall-limit "${WALL_LIMIT:-420}" ${args//,/ } \
    --out "/tmp/runs/boil_$name.pkl" > "/tmp/runs/boil_$name.txt" 2>&1 &
  pids+=($!)
done
if [ -n "${TESTS:-}" ]; then
  timeout "${T_TESTS:-300}" python3 -m pytest -q -p no:cacheprovider --import-mode=importlib \
    $(for f in $TESTS; do echo "$R/$f"; done) -k cuda > "$OUT/pytest.log" 2>&1 &
  pids+=($!)
fi
for pid in "${pids[@]}"; do wait "$pid"; done
[ -f "$OUT/pytest.log" ] && tail -4 "$OUT/pytest.log" | tee -a "$OUT/logs.txt"
cd /tmp/runs
for f in boil_*.txt; do echo "== $f"; grep -v "^ *$" "$f" | tail -30; done >> "$OUT/logs.txt"
for W in ${PACK:-}; do
  ls boil_"$W"*.pkl > /dev/null 2>&1 && tar -czf "$OUT/boil_$W.tar.gz" boil_"$W"*.pkl && rm boil_"$W"*.pkl
done
for f in boil_*.pkl; do [ -f "$f" ] && gzip -c "$f" > "$OUT/$f.gz"; done
ls -la "$OUT" >> "$OUT/logs.txt"
cat "$OUT/logs.txt"
