"""Steps per second of gairl's environments from Python (`make bench`; docs/python.md):
one gairl.make("CartPole-v1") with random actions (the per-step cost of the Python layer is
this figure against `gairl env bench`'s C++ one), gairl.vector.make("CartPole-v1", 64), and
the same 64 envs in bench/python_vector_standin.py (a pure-Python CartPole-v1 in a
SyncVectorEnv-shaped loop, standing in for gymnasium, which is not installable here) and, where
gymnasium is importable, gymnasium.vector.SyncVectorEnv of gymnasium's own CartPole-v1.
Each case is timed in --rounds rounds taken in turn (single, vector, stand-in, single, ...), so
a load that comes and goes on a shared machine falls on every case alike; a line gives the
median of its rounds (wall clock), and the ratio is the median of the rounds' vector /
stand-in ratios.
Usage: PYTHONPATH=BUILD/python python3 bench/python_bench.py [--cli BUILD/apps/gairl]
One JSON line per case."""

import argparse
import json
import statistics
import subprocess
import time

import numpy as np

import gairl
from python_vector_standin import StandInCartPole, StandInSyncVector


def timed(step_batch, min_seconds):
    """Calls step_batch() (which returns the steps it made) until min_seconds have passed."""
    step_batch()  # warm-up
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < min_seconds:
        steps += step_batch()
    return steps / (time.perf_counter() - t0)


def single_env(env_id):
    env = gairl.make(env_id)
    env.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, env.action_space.n, 10_000).tolist()

    def batch():
        for a in actions:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        return len(actions)

    return batch


def stepping(vec, actions, num_envs):
    """One batch of a vector env's cases: every pre-drawn action of `actions` in turn (the env
    resets its own ended episodes); returns the env steps taken."""
    def batch():
        for a in actions:
            vec.step(a)
        return len(actions) * num_envs

    return batch


def vector_env(env_id, num_envs):
    vec = gairl.vector.make(env_id, num_envs, seed=0)
    vec.reset()
    vec.action_space.seed(0)
    actions = [vec.action_space.sample() for _ in range(200)]

    return stepping(vec, actions, num_envs)


def standin_vector_env(num_envs):
    vec = StandInSyncVector([StandInCartPole() for _ in range(num_envs)])
    vec.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = [rng.integers(0, 2, num_envs).tolist() for _ in range(200)]

    return stepping(vec, actions, num_envs)


def gymnasium_vector_env(num_envs):
    """gymnasium.vector.SyncVectorEnv of gymnasium's own CartPole-v1, or None when gymnasium is not
    importable (it is not on Debian 12 here)."""
    try:
        import gymnasium
    except ImportError:
        return None
    vec = gymnasium.vector.SyncVectorEnv([lambda: gymnasium.make("CartPole-v1")] * num_envs)
    vec.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = [rng.integers(0, 2, num_envs) for _ in range(200)]

    return stepping(vec, actions, num_envs)


def cpp_steps_per_s(cli, env_id):
    out = subprocess.run([cli, "env", "bench", "--env", env_id], capture_output=True, text=True,
                         check=True).stdout
    return json.loads(out.strip().splitlines()[-1])["steps_per_s"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cli", help="the gairl executable, for the C++ figure to compare with")
    ap.add_argument("--seconds", type=float, default=2.0,
                    help="time per case, all rounds together (default 2)")
    ap.add_argument("--rounds", type=int, default=5, help="rounds per case (default 5)")
    args = ap.parse_args()
    env_id, n = "CartPole-v1", 64
    cases = {"single": single_env(env_id), "vector": vector_env(env_id, n),
             "standin": standin_vector_env(n)}
    gym = gymnasium_vector_env(n)
    if gym is not None:
        cases["gymnasium"] = gym
    wall = {k: [] for k in cases}
    for _ in range(max(1, args.rounds)):
        for name, batch in cases.items():
            wall[name].append(timed(batch, args.seconds / max(1, args.rounds)))

    def figures(name):
        return {"steps_per_s": round(statistics.median(wall[name])), "rounds": len(wall[name])}

    py = statistics.median(wall["single"])
    line = {"case": "python single env", "env": env_id, **figures("single")}
    if args.cli:
        cpp = cpp_steps_per_s(args.cli, env_id)
        line.update(cpp_steps_per_s=cpp, python_overhead_us_per_step=round(1e6 / py - 1e6 / cpp, 2))
    print(json.dumps(line), flush=True)
    print(json.dumps({"case": "python vector env", "env": env_id, "num_envs": n,
                      **figures("vector")}), flush=True)
    ratios = [v / s for v, s in zip(wall["vector"], wall["standin"])]
    print(json.dumps({"case": "stand-in SyncVectorEnv (pure-Python CartPole-v1, not gymnasium)",
                      "env": env_id, "num_envs": n, **figures("standin"),
                      "gairl_vector_ratio": round(statistics.median(ratios), 1)}),
          flush=True)
    if "gymnasium" in cases:
        ratios = [v / g for v, g in zip(wall["vector"], wall["gymnasium"])]
        print(json.dumps({"case": "gymnasium.vector.SyncVectorEnv (gymnasium's CartPole-v1)",
                          "env": env_id, "num_envs": n, **figures("gymnasium"),
                          "gairl_vector_ratio": round(statistics.median(ratios), 1)}), flush=True)
    else:
        print(json.dumps({"case": "gymnasium.vector.SyncVectorEnv", "skipped":
                          "gymnasium is not importable (not in Debian 12's archive)"}), flush=True)


if __name__ == "__main__":
    main()
