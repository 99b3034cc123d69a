#!/usr/bin/env bash
# One device call of a session (wheels of shared/gpu/prepare.sh already in /tmp/site), PART = tests | bench | waves:
#   tests: the cuda variants of the tests of the kernels never run on a GPU (issues 7, 8, 9), then the 2D stage
#          benchmark at 1e6 particles;
#   bench: the 2D benchmark at 4e6 particles and the finer wave example (res 30), timed;
#   waves: (the finer wave example at EXAMPLE_RESOLUTION first, if set) the breaking-mode sweep at h/l0 = SWEEP_RESOLUTION (30) with its cases side by side (SWEEP_SET: e.g.
#          "--set pressure_preconditioner=multigrid");
#   bench3d: the 3D benchmark at BENCH3 (1200000 asked: the bench's scaling lands at ~0.87x) particles, with the
#          multigrid rows, then the cuda variants of the issue-9 and multigrid tests;
#   second: as first, with the finer boiling example (issue 9 item 7, BOIL_RESOLUTION 120) for the wave example;
#   first: bench3d's benchmark, then the finer wave example at EXAMPLE_RESOLUTION (34), then bench3d's tests (the
#          three items of issues 4, 5 and 9 that only a GPU can show, in one call, in order of worth).
# Each part under its own time limit; results in $OUT (8 files at most).
set -uo pipefail
source "$(dirname "$0")/gpu_env.sh"  # install the checkout, R = checkout, cd /tmp
bench() {  # dim count tag timeout
  timeout "$4" python3 -m warp_mps bench --device cuda:0 --dim "$1" --particle-count "$2" --repeat "${REPEAT:-3}" \
    --quiet --json "$OUT/bench_$3.json" > "$OUT/bench_$3.md" 2>&1
  echo "bench $3 rc=$?"; grep -E "particles\*\*|bandwidth|whole step" "$OUT/bench_$3.md" | head -8
}
example() {  # the wave example at EXAMPLE_RESOLUTION (30), timed, and its breaking plot
  timeout "${T_EXAMPLE:-200}" python3 "$R/examples/wave_breaking.py" --device cuda:0 --resolution "${EXAMPLE_RESOLUTION:-30}" \
    --stage-path None --h5 /tmp/wb_fine.h5 2>&1 | tr '\r' '\n' | grep -v "^ *$" | tail -3 | tee "$OUT/example_fine.txt"
  timeout 60 python3 "$R/tools/plot_breaking.py" /tmp/wb_fine.h5 --out "$OUT/wave_breaking_fine.png" 2>&1 | tail -2
}
tests9() {  # the cuda variants of the tests of the kernels never yet run on a GPU (issue 9, multigrid)
  timeout "${T_TESTS:-150}" python3 -m pytest -q -p no:cacheprovider --import-mode=importlib \
    "$R/tests/test_multigrid.py" "$R/tests/test_surface_tension.py" "$R/tests/test_bubbles.py" \
    "$R/tests/test_boiling.py" "$R/tests/test_phase_change.py" -k "cuda" 2>&1 | tee "$OUT/pytest9.log" | tail -6
}
boil() {  # the boiling example finer (issue 9 item 7), timed, with its radius plot
  timeout "${T_BOIL:-240}" python3 "$R/examples/nucleate_boiling.py" --device cuda:0 --resolution "${BOIL_RESOLUTION:-120}" --num-frames "${BOIL_FRAMES:-30}" \
    --stage-path None --h5 /tmp/nb_fine.h5 ${BOIL_PNG:+--png-dir "$OUT/png"} --verbose 2>&1 | tr "\r" "\n" | grep -E "frame|particles|steps|Error|error" | tail -30 | tee "$OUT/boiling_fine.txt"
  [ -f /tmp/nb_fine.h5 ] && cp /tmp/nb_fine.h5 "$OUT/" 2>/dev/null
}
case "${PART:?PART = tests | bench | waves | bench3d | first | second | boil}" in
  tests)
    nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv | tee "$OUT/gpu.txt"
    timeout "${T_TESTS:-240}" python3 -m pytest -q -p no:cacheprovider --import-mode=importlib \
      "$R/tests/test_thermal.py" "$R/tests/test_mafl.py" "$R/tests/test_inflow.py" "$R/tests/test_relocation.py" \
      "$R/tests/test_pressure_options.py" "$R/tests/test_pressure_solve.py" -k "cuda" 2>&1 \
      | tee "$OUT/pytest.log" | tail -6
    bench 2 1000000 2d_1m "${T_BENCH:-300}"
    ;;
  bench)
    bench 2 4000000 2d_4m "${T_BENCH:-330}"
    example
    ;;
  waves)
    if [ -n "${EXAMPLE_RESOLUTION:-}" ]; then  # the finer example first: it also fills the kernel cache the cases share
      example
    fi
    timeout "${SWEEP_TIMEOUT:-540}" python3 -m warp_mps sweep wave_breaking --device cuda:0 --jobs "${JOBS:-9}" \
      --slopes ${SLOPES:-0.05 0.1 0.3} --periods ${PERIODS:-0.8 1.2 1.6} --resolution "${SWEEP_RESOLUTION:-30}" \
      --out "$OUT/sweep" --quiet ${SWEEP_SET:-} 2> "$OUT/sweep.err" | tail -3
    echo "sweep rc=$?"; tail -3 "$OUT/sweep.err"
    ;;
  bench3d)
    bench 3 "${BENCH3:-1200000}" 3d "${T_BENCH:-400}"
    tests9
    ;;
  first)
    nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv | tee "$OUT/gpu.txt"
    bench 3 "${BENCH3:-1200000}" 3d "${T_BENCH:-300}"
    EXAMPLE_RESOLUTION=${EXAMPLE_RESOLUTION:-34} example
    tests9
    ;;
  boil)  # the finer boiling example (with BOIL_PNG=1 its frames as PNG under $OUT/png), then the issue-9 cuda tests
    boil
    tests9
    ;;
  second)  # issue 4's finer example is done (session 5): the 3D bench, the finer boiling example, the issue-9 tests
    nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv | tee "$OUT/gpu.txt"
    bench 3 "${BENCH3:-1200000}" 3d "${T_BENCH:-300}"
    boil
    tests9
    ;;
esac
