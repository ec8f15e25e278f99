"""The cost per step of your own Python environment inside gairl (`make bench`; docs/python.md,
"Your own environment"): the corridor of tests/python/corridor.py stepped by a Python loop, and
the same environment stepped by gairl's C++ side through the callback (what every trainer
does), random actions, resets included. The difference is the callback's cost per step: taking
the GIL, converting the action, checking and copying the returned observation.
Usage: PYTHONPATH=BUILD/python python3 bench/python_custom_env_bench.py
One JSON line per case."""

import argparse
import json
import pathlib
import sys
import time

import numpy as np

import gairl

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests" / "python"))
from corridor import Corridor  # noqa: E402


def python_loop(steps):
    env = Corridor()
    env.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, 2, steps).tolist()
    t0 = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - t0)


def best_of(f, repeats):
    return max(f() for _ in range(repeats))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200_000, help="steps per case (default 200000)")
    ap.add_argument("--repeats", type=int, default=3, help="best of this many (default 3)")
    args = ap.parse_args()
    py = best_of(lambda: python_loop(args.steps), args.repeats)
    with gairl.CustomEnv(Corridor, id="Corridor-bench").registered() as env_id:
        cpp = best_of(lambda: gairl.custom.time_env_steps(env_id, args.steps), args.repeats)
    print(json.dumps({"case": "python env, python loop", "steps_per_s": round(py),
                      "us_per_step": round(1e6 / py, 2)}), flush=True)
    print(json.dumps({"case": "python env, stepped by gairl (C++)", "steps_per_s": round(cpp),
                      "us_per_step": round(1e6 / cpp, 2),
                      "callback_us_per_step": round(1e6 / cpp - 1e6 / py, 2)}), flush=True)


if __name__ == "__main__":
    main()
