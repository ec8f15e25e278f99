#!/usr/bin/env bash
# `gairl run --jobs`: the wall time of one run with its agents one after the other (--jobs 1) and
# on every core (--jobs N, N = the cores available), and proof that both give the same results.
# Usage: scripts/bench-jobs.sh BUILD_DIR [CASE…]   CASE: cartpole (make run's run, the default)
#        or hopper-reduced (configs/paper/fig7-8-reduced.toml's Hopper settings, ~10 min more).
# Prints one JSON line per case: wall seconds of each, their ratio, user CPU seconds, and
# `identical` (summary less wall times, curves, policies and the feedback log less its header and
# run id, compared byte for byte) and the load average after the pair.
set -euo pipefail
build=${1:-build/Release}; shift || true
gairl="$build/apps/gairl"
cases=("$@"); [ ${#cases[@]} -gt 0 ] || cases=(cartpole)
cores=$(nproc)
work=$(mktemp -d "${TMPDIR:-/tmp}/gairl-bench-jobs.XXXXXX")
trap 'rm -rf "$work"' EXIT

args_of() {
  case "$1" in
    cartpole) echo "" ;;
    hopper-reduced) echo "configs/paper/base/hopper.toml --set gail.total_steps=50000 \
--set part2.total_steps=100000 --set feedback.feedback_probability=0.027" ;;
    *) echo "bench-jobs: unknown case '$1' (expected cartpole or hopper-reduced)" >&2; exit 2 ;;
  esac
}

timed_run() {  # CASE JOBS -> prints "wall user"
  local out="$work/$1-j$2"
  local args; args=$(args_of "$1")
  # shellcheck disable=SC2086
  /usr/bin/env time -f "%e %U" -o "$out.time" "$gairl" run $args --quiet --jobs "$2" --out "$out" >/dev/null
  cat "$out.time"
}

same_results() {  # DIR1 DIR2 -> "true"/"false"
  local a=$1 b=$2
  python3 - "$a/summary.json" "$b/summary.json" <<'PY' || { echo false; return; }
import json, sys
def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if "wall" not in k and "seconds" not in k
                and k not in ("jobs", "out", "started", "finished")}
    if isinstance(o, list):
        return [strip(v) for v in o]
    return o
a, b = (strip(json.load(open(p))) for p in sys.argv[1:])
sys.exit(0 if a == b else 1)
PY
  # The feedback logs less their header (creation time) and the run id (the folder's name).
  cmp -s <(tail -n +2 "$a/feedback.jsonl" | sed 's/"run":"[^"]*"//') \
         <(tail -n +2 "$b/feedback.jsonl" | sed 's/"run":"[^"]*"//') || { echo false; return; }
  diff -rq "$a/curves" "$b/curves" >/dev/null && diff -rq "$a/policies" "$b/policies" >/dev/null \
    && echo true || echo false
}

for c in "${cases[@]}"; do
  args_of "$c" >/dev/null
  read -r w1 u1 < <(timed_run "$c" 1)
  read -r wn un < <(timed_run "$c" "$cores")
  same=$(same_results "$work/$c-j1" "$work/$c-j$cores")
  ratio=$(python3 -c "print(round($wn / $w1, 3))")
  echo "{\"case\":\"$c\",\"cores\":$cores,\"jobs1_wall_s\":$w1,\"jobsN_wall_s\":$wn,\"ratio\":$ratio,\"jobs1_user_s\":$u1,\"jobsN_user_s\":$un,\"identical\":$same,\"loadavg_after\":\"$(cut -d' ' -f1-3 /proc/loadavg)\"}"
done
