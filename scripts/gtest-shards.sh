#!/usr/bin/env bash
# Runs one GoogleTest binary as N processes at once, each a shard of its tests (GoogleTest's
# GTEST_TOTAL_SHARDS / GTEST_SHARD_INDEX: test i goes to shard i mod N), so that a long serial
# run uses every core. Each shard's output goes to LOGDIR/shard-K.log and is printed once all
# have ended, in shard order; the exit status is the first failed shard's (0 when all passed).
#   scripts/gtest-shards.sh N LOGDIR BINARY [GOOGLETEST ARGUMENTS...]
# `make test-tsan` runs the server tests so under ThreadSanitizer (one process was 60 s of its
# 67 s; docs/performance.md).
set -uo pipefail
n=${1:?usage: scripts/gtest-shards.sh N LOGDIR BINARY [ARGS...]}
logdir=${2:?usage: scripts/gtest-shards.sh N LOGDIR BINARY [ARGS...]}
bin=${3:?usage: scripts/gtest-shards.sh N LOGDIR BINARY [ARGS...]}
shift 3
[[ $n =~ ^[1-9][0-9]?$ ]] || { echo "gtest-shards: N must be 1-99 (got '$n')" >&2; exit 2; }
[ -x "$bin" ] || { echo "gtest-shards: $bin is not an executable test binary" >&2; exit 2; }
mkdir -p "$logdir" || exit 2
pids=()
for ((k = 0; k < n; k++)); do
  GTEST_TOTAL_SHARDS=$n GTEST_SHARD_INDEX=$k "$bin" "$@" >"$logdir/shard-$k.log" 2>&1 &
  pids+=($!)
done
status=0
for ((k = 0; k < n; k++)); do
  wait "${pids[$k]}"; rc=$?
  echo "== $(basename "$bin") shard $((k + 1)) of $n (exit $rc)"
  cat "$logdir/shard-$k.log"
  if [ $rc != 0 ] && [ $status = 0 ]; then status=$rc; fi
done
exit $status
