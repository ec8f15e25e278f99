#!/usr/bin/env bash
# How long a fresh machine takes from `git clone` to `make run`'s results table: clones this
# repository's HEAD into a temporary folder and runs `make run` there with the compiler cache off,
# timing its three steps — the apt step (scripts/install-deps.sh build, as `make run` does),
# configure + build of `gairl`, the run — and what the apt step downloads on a fresh Debian 12
# machine (scripts/deps-size.py: not timed, every package being installed here). Prints one JSON line; with --readme writes the sentence between README's
# `make-run-time` markers. Run it on an idle machine (~5-8 min on 2 cores).
#   scripts/clone-to-table.sh [--readme]
set -euo pipefail
cd "$(dirname "$0")/.."
readme=0; [ "${1:-}" = --readme ] && readme=1
work=$(mktemp -d "${TMPDIR:-/tmp}/gairl-clone.XXXXXX")
trap 'rm -rf "$work"' EXIT
now() { date +%s.%N; }
t0=$(now)
git clone -q "$PWD" "$work/gairl"
cd "$work/gairl"
t1=$(now)
scripts/install-deps.sh build > "$work/deps.log"
t2=$(now)
CCACHE_DISABLE=1 make run > "$work/run.log" 2> "$work/run.err"
t3=$(now)
grep -q '^GAIRL ' "$work/run.log" || { echo "clone-to-table: make run printed no table" >&2; cat "$work/run.err" >&2; exit 1; }
run_s=$(python3 -c "import json,glob; print(round(json.load(open(sorted(glob.glob('runs/*/summary.json'))[-1]))['wall_s'], 1))")
read -r clone deps build_and_run total <<<"$(python3 -c "print(round($t1-$t0,1), round($t2-$t1,1), round($t3-$t2,1), round($t3-$t0,1))")"
build=$(python3 -c "print(round($build_and_run - $run_s, 1))")
commit=$(git rev-parse --short HEAD)
echo "{\"commit\":\"$commit\",\"cores\":$(nproc),\"clone_s\":$clone,\"apt_step_s\":$deps,\"apt_step\":\"$(head -n1 "$work/deps.log")\",\"configure_build_s\":$build,\"run_s\":$run_s,\"total_s\":$total,\"loadavg\":\"$(cut -d' ' -f1-3 /proc/loadavg)\"}"
if [ $readme = 1 ]; then
  cd - >/dev/null
  mins() { python3 -c "s=round($1); print(f'{s//60} min {s%60} s' if s >= 60 else f'{s} s')"; }
  read -r bn bmb <<<"$(scripts/deps-size.py build | python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["packages"], d["download_mb"])')"
  read -r an amb <<<"$(scripts/deps-size.py all | python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["packages"], d["download_mb"])')"
  line="From \`git clone\` to this table on a fresh clone (commit $commit, $(nproc) idle cores, no compiler cache; \`scripts/clone-to-table.sh\`): $(mins "$total") with the apt step taking $(mins "$deps") on a machine that already has the packages — the clone $(mins "$clone"), configure and build of \`gairl\` alone $(mins "$build"), the run $(mins "$run_s"). On a fresh Debian 12 machine add the apt step's download and installation: $bmb MB in $bn packages for \`make run\` (\`scripts/install-deps.sh build\`), $amb MB in $an for everything \`make test\` uses (\`scripts/deps-size.py\`)."
  grep -q '<!-- make-run-time begin' README.md || { echo "clone-to-table: README.md lacks the make-run-time markers" >&2; exit 1; }
  awk -v line="$line" '/<!-- make-run-time begin/ { print; print line; skip = 1; next }
    /<!-- make-run-time end/ { skip = 0 } !skip { print }' README.md > "$work/README.md"
  cp "$work/README.md" README.md
  echo "clone-to-table: README.md's make-run-time sentence regenerated"
fi
