#!/usr/bin/env bash
# Regenerates the `make run` table in README.md: runs `gairl run` on its built-in default (what
# `make run` does) and writes the table it prints, with the machine, build and wall time it was
# measured with, between README's `make-run-table` markers. Nothing else in README changes.
#   scripts/readme-table.sh [BUILD_DIR]      (default build/Release; ~2-4 min on 2 cores)
# The deterministic columns (returns, env steps, feedback) are the same on every x86-64 machine
# for the portable build; wall s is this machine's. tests/pipeline/golden_test.cc pins the
# numbers of a reduced run in `make test`.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/Release}
gairl="$build/apps/gairl"
[ -x "$gairl" ] || { echo "readme-table: $gairl is not built (make build)" >&2; exit 1; }
grep -q '^GAIRL_NATIVE:BOOL=OFF' "$build/CMakeCache.txt" ||
  { echo "readme-table: $build is a GAIRL_NATIVE build; its numbers are this CPU's" >&2; exit 1; }
grep -q '<!-- make-run-table begin' README.md && grep -q '<!-- make-run-table end' README.md ||
  { echo "readme-table: README.md lacks the make-run-table markers" >&2; exit 1; }
work=$(mktemp -d -t gairl-readme.XXXXXX)
trap 'rm -rf "$work"' EXIT
# The commit the binary is taken to be built from: HEAD when the run starts.
commit=$(git rev-parse --short HEAD)
[ -z "$(git status --porcelain -- src apps CMakeLists.txt)" ] || commit="$commit + local changes"
cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1)
start=$(date +%s)
"$gairl" run --out "$work/run" > "$work/stdout.txt"
minutes=$(( ($(date +%s) - start + 30) / 60 ))
{
  echo "Measured by \`scripts/readme-table.sh\` (commit $commit, $(nproc) cores of an $cpu,"
  echo "about $minutes min; mean ± std of the true return over 100 evaluation episodes):"
  echo
  echo '```'
  sed -n '/^agent /,/^BC /p' "$work/stdout.txt"
  echo '```'
} > "$work/block.md"
[ "$(grep -c . "$work/block.md")" -ge 9 ] ||
  { echo "readme-table: gairl run printed no table:" >&2; cat "$work/stdout.txt" >&2; exit 1; }
awk -v block="$work/block.md" '
  /<!-- make-run-table begin/ { print; while ((getline line < block) > 0) print line; skip = 1; next }
  /<!-- make-run-table end/ { skip = 0 }
  !skip { print }' README.md > "$work/README.md"
cp "$work/README.md" README.md
echo "readme-table: README.md's make run table regenerated"
