#!/usr/bin/env bash
# The live benchmark of #20: `gairl serve` on its default settings, driven in Debian's chromium by
# the scripted person (tests/web/person.mjs: presses at human rates, judged from the drawn scene),
# then the same session with the person idle; per seed it prints the final 100-episode evaluation
# beside the demonstrations', press-to-acknowledge latency (median, p99) and the shown frame
# rate vs the requested (tests/web/bench-live.mjs). One seed per gairl serve invocation.
#   scripts/bench-live.sh [BUILD_DIR] [--task ENV] [--minutes M] [--no-idle] [SEED ...] [-- SERVE ARGS]
# Defaults: CartPole-v1, seed 0, the session length of the issue's goals (CartPole 10 min,
# MountainCar 15, LunarLander 20). Results: runs/bench-live/<task>-seed<S>-<active|idle>/result.json.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/Release task=CartPole-v1 minutes="" idle=1 seeds=() extra=()
while [ $# -gt 0 ]; do
  case $1 in
    --task) task=$2; shift ;;
    --minutes) minutes=$2; shift ;;
    --no-idle) idle=0 ;;
    --) shift; extra=("$@"); break ;;
    [0-9]*) seeds+=("$1") ;;
    -*) echo "bench-live: unknown option $1" >&2; exit 2 ;;
    *) build=$1 ;;
  esac
  shift
done
[ ${#seeds[@]} -gt 0 ] || seeds=(0)
if [ -z "$minutes" ]; then
  case $task in MountainCar-v0) minutes=15 ;; LunarLander-v2) minutes=20 ;; *) minutes=10 ;; esac
fi
. scripts/web-prereqs.sh
web_prereqs bench-live
people=(active); [ $idle = 1 ] && people+=(idle)
status=0
echo "== bench-live: $task, $minutes-minute sessions, seeds ${seeds[*]} ($(nproc) cores)"
for s in "${seeds[@]}"; do
  for who in "${people[@]}"; do
    CHROMIUM="$chromium" node tests/web/bench-live.mjs "$gairl" "runs/bench-live/$task-seed$s-$who" \
      --seed "$s" --person "$who" --task "$task" --minutes "$minutes" -- "${extra[@]}" || status=1
  done
done
exit $status
