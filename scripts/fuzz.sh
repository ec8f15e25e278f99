#!/usr/bin/env bash
# Runs the libFuzzer targets of fuzz/ (built by `make fuzz-build` into BUILD_DIR) on their
# committed seed corpora, fuzz/corpus/<target>/, which are only read.
#   scripts/fuzz.sh BUILD_DIR runs N      each target for N executions, seed 1 (`make test`)
#   scripts/fuzz.sh BUILD_DIR seconds S   each target for S seconds (`make fuzz`); the inputs it
#                                         finds are kept in BUILD_DIR/corpus/<target>/ for the
#                                         next run
# A crash, leak, sanitizer report, hang (> 10 s on one input) or broken invariant stops with the
# input saved as BUILD_DIR/crashes/<target>-…: fix it, add a regression test, and commit the
# input to fuzz/corpus/<target>/ (docs/architecture.md, "Tests").
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:?usage: scripts/fuzz.sh BUILD_DIR runs N | seconds S}
mode=${2:?}
amount=${3:?}
case $mode in
  runs) limit=(-runs="$amount" -seed=1) ;;
  seconds) limit=(-max_total_time="$amount") ;;
  *) echo "fuzz: mode must be runs or seconds (got $mode)" >&2; exit 2 ;;
esac
# The readers that take a path and the feedback log's fsync'ed appends write to a scratch folder
# under TMPDIR: a memory file system when there is one.
if [ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ]; then export TMPDIR=/dev/shm; fi
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
mkdir -p "$build/crashes" "$build/logs"
status=0
for seeds in fuzz/corpus/*/; do
  t=$(basename "$seeds")
  bin="$build/fuzz_$t"
  [ -x "$bin" ] || { echo "fuzz: $bin is not built (make fuzz-build)" >&2; exit 1; }
  # New inputs go to the first folder: a scratch one for bounded runs, the kept one otherwise.
  if [ "$mode" = runs ]; then work="$build/scratch/$t"; rm -rf "$work"; else work="$build/corpus/$t"; fi
  mkdir -p "$work"
  log="$build/logs/$t.log"
  start=$(date +%s%N)
  if "$bin" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$build/crashes/$t-" "$work" "$seeds" >"$log" 2>&1; then
    ms=$((($(date +%s%N) - start) / 1000000))
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
    printf 'fuzz: %-17s %7s inputs in %3d.%01d s, %s\n' "$t" "${execs:-?}" $((ms / 1000)) \
      $((ms % 1000 / 100)) "${cov:-cov: ?}"
  else
    status=1
    echo "fuzz: $t FAILED (log: $log); the input is under $build/crashes/:" >&2
    grep -E 'ERROR|SUMMARY|invariant|uncaught|Test unit written' "$log" | head -8 >&2 || tail -20 "$log" >&2
  fi
done
if [ "$mode" = runs ]; then rm -rf "$build/scratch"; fi
exit $status
