#!/usr/bin/env bash
# Runs every benchmark and prints its figures. Usage: scripts/bench.sh BUILD_DIR
set -euo pipefail
build=${1:-build/Release}
gairl="$build/apps/gairl"
for b in "$build"/bench/*_bench; do
  [ -x "$b" ] || continue
  echo "== $(basename "$b")"
  "$b" --benchmark_counters_tabular=true
done
# The same figures from the command line, one JSON line per case.
for sub in "bench nn" "env bench" "bench rl" "bench gail"; do
  group=${sub%% *}; leaf=${sub##* }
  if "$gairl" --help 2>/dev/null | grep -qE "^ +$group( |\$)" &&
     "$gairl" "$group" --help 2>/dev/null | grep -qE "^ +$leaf( |\$)"; then
    echo "== gairl $sub"
    "$gairl" $sub
  fi
done
# The Python module's figures (bench/python_bench.py), with the interpreter CMake chose for it.
if [ -d "$build/python/gairl" ]; then
  python=$(sed -n 's/^Python3_EXECUTABLE:[A-Z]*=//p' "$build/CMakeCache.txt")
  echo "== python (bench/python_bench.py)"
  PYTHONPATH="$build/python" "${python:-python3}" "$(dirname "$0")/../bench/python_bench.py" --cli "$gairl"
  echo "== python, your own environment (bench/python_custom_env_bench.py)"
  PYTHONPATH="$build/python" "${python:-python3}" "$(dirname "$0")/../bench/python_custom_env_bench.py"
fi
# `gairl run --jobs 1` against every core on make run's run (~2.5 min on 2 cores; BENCH_JOBS=0
# skips it, BENCH_JOBS="cartpole hopper-reduced" adds the ~10-minute Hopper case).
if [ "${BENCH_JOBS:-cartpole}" != 0 ]; then
  echo "== gairl run --jobs (scripts/bench-jobs.sh)"
  # shellcheck disable=SC2086
  "$(dirname "$0")/bench-jobs.sh" "$build" ${BENCH_JOBS:-cartpole}
fi
