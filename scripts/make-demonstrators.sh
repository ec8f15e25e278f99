#!/usr/bin/env bash
# Trains the demonstrators on the true reward and records the shipped demonstration datasets
# (docs/demonstrations.md says how each was made and what it scores). Usage:
#   scripts/make-demonstrators.sh BUILD_DIR [ENV_ID …]      (default: all six tasks)
# Writes runs/demonstrators/<env>/ (training runs), data/demonstrators/<env>/{optimal,suboptimal}/
# (policy folders, TD3 ones with critic.safetensors; `demos select` also records the optimal one's
# return over 100 episodes, extra.reference_eval, which `gairl report` normalises by) and
# data/demos/<env>/{optimal,suboptimal}/.
set -euo pipefail
build=${1:-build/Release}
shift || true
gairl="$build/apps/gairl"
envs=("$@")
[ ${#envs[@]} -gt 0 ] || envs=(CartPole-v1 MountainCar-v0 LunarLander-v2 InvertedDoublePendulum-v4 Hopper-v4 HalfCheetah-v4)

for env in "${envs[@]}"; do
  run="runs/demonstrators/$env"
  case $env in
    CartPole-v1)
      # rl-baselines3-zoo's tuned DQN, evaluated (and its policy kept) every 512 steps: its
      # curve climbs from ~20 to 500 in a few thousand steps, and the suboptimal pick needs
      # evaluations in between.
      train=(--algo dqn --config "configs/dqn/$env.toml" --set loop.eval_freq=512)
      record=() ;;
    MountainCar-v0)
      # rl-baselines3-zoo's tuned DQN, evaluated (and its policy kept) every 2,000 steps.
      train=(--algo dqn --config "configs/dqn/$env.toml" --set loop.eval_freq=2000)
      record=() ;;
    LunarLander-v2)
      # The zoo's DQN setting with the paper's 2×100 tanh network, one update every 4 steps and
      # 300k steps: the zoo's own [256, 256] ReLU network diverged here (docs/demonstrations.md).
      train=(--algo dqn --config "configs/dqn/$env.toml" --steps 300000
             --set 'dqn.net.hidden=[100, 100]' --set 'dqn.net.activation="tanh"'
             --set loop.gradient_steps=1 --set loop.learning_starts=1000
             --set loop.eval_freq=2000)
      record=() ;;
    InvertedDoublePendulum-v4)
      # TD3 with the paper's 2×100 tanh networks (the zoo's 400-300 ones cost 12× the time).
      train=(--algo td3 --env "$env" --steps 60000 --set loop.learning_starts=5000
             --set loop.eval_freq=2500)
      record=(--max-steps 200) ;;
    Hopper-v4|HalfCheetah-v4)
      # 100k steps (the zoo trains 1M): what fits a development session on 2 cores.
      train=(--algo td3 --env "$env" --steps 100000 --set loop.learning_starts=10000
             --set loop.eval_freq=5000)
      record=(--max-steps 200) ;;
    *) echo "unknown task $env" >&2; exit 2 ;;
  esac
  if [ ! -f "$run/summary.json" ]; then
    if [ -f "$run/checkpoint.safetensors" ]; then
      "$gairl" train --resume "$run" -q
    else
      "$gairl" train "${train[@]}" --seed 0 --set run.save_eval_policies=true \
        --set run.checkpoint_freq=20000 --out "$run" -q
    fi
  fi
  "$gairl" demos select "$run" --fraction 0.6 --episodes 20 --out "data/demonstrators/$env"
  for q in optimal suboptimal; do
    "$gairl" demos record "data/demonstrators/$env/$q" --episodes 10 --seed 3000000 \
      --quality $q "${record[@]}" --out "data/demos/$env/$q"
  done
done
