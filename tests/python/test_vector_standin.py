"""The benchmark's stand-in for Gymnasium's SyncVectorEnv (bench/python_vector_standin.py) is
CartPole-v1: from the same state, with the same actions, its pure-Python dynamics follow
gairl's C++ CartPole-v1 (float32 observations within rounding) and end the episode at the same
step; its vector loop autoresets as Gymnasium 0.29 does."""

import pathlib
import sys

import numpy as np

import gairl

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "bench"))
from python_vector_standin import StandInCartPole, StandInSyncVector  # noqa: E402


def test_standin_follows_gairls_cartpole():
    env = gairl.make("CartPole-v1")
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        standin = StandInCartPole()
        standin.reset(seed=0)
        standin.state = tuple(float(v) for v in obs)
        actions = np.random.default_rng(seed).integers(0, 2, 500)
        for t, a in enumerate(actions):
            want = env.step(int(a))
            got = standin.step(int(a))
            assert np.allclose(got[0], want[0], rtol=1e-4, atol=1e-5), (seed, t)
            assert got[2:4] == want[2:4], (seed, t)
            if want[2] or want[3]:
                break
        assert t > 5


def test_standin_vector_autoresets():
    vec = StandInSyncVector([StandInCartPole() for _ in range(4)])
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (4, 4) and obs.dtype == np.float32
    ended = 0
    for _ in range(200):
        obs, rew, term, trunc, info = vec.step([1, 1, 1, 1])
        if "final_observation" in info:
            done = np.flatnonzero(term | trunc)
            ended += len(done)
            for i in done:
                assert abs(info["final_observation"][i][0]) > 2.4 or \
                    abs(info["final_observation"][i][2]) > 0.2094
                assert np.all(np.abs(obs[i]) <= 0.05)  # the new episode's first observation
    assert ended >= 4
