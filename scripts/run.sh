#!/usr/bin/env bash
# `make run`: the project's main job on its built-in default — `gairl run`: GAIRL and the four
# comparison agents on CartPole-v1 from the shipped suboptimal demonstrations with the simulated
# trainer (configs/gairl/cartpole.toml), into runs/<env>__gairl__<seed>__<time>/.
# Usage: scripts/run.sh BUILD_DIR [ARGS…]   (ARGS go to `gairl run`, e.g. a config or --set k=v)
set -euo pipefail
build=${1:-build/Release}; shift || true
exec "$build/apps/gairl" run "$@"
