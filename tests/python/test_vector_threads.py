"""gairl.vector.make(..., threads=N): the environments stepped on N threads in C++ give exactly
the arrays of threads=1."""

import numpy as np
import pytest

import gairl


def rollout(env_id, n, threads, steps):
    vec = gairl.vector.make(env_id, n, seed=11, threads=threads)
    vec.action_space.seed(5)
    out = [vec.reset()[0]]
    for _ in range(steps):
        obs, rew, term, trunc, info = vec.step(vec.action_space.sample())
        finals = info.get("final_observation")
        out += [obs, rew, term, trunc]
        if finals is not None:
            out.append(np.stack([f if f is not None else np.zeros_like(obs[0]) for f in finals]))
    return vec, out


@pytest.mark.parametrize("env_id,n,threads", [("CartPole-v1", 7, 3), ("Hopper-v4", 5, 2),
                                              ("LunarLander-v2", 4, 4)])
def test_threads_give_the_single_thread_results(env_id, n, threads):
    one, ref = rollout(env_id, n, 1, 120)
    many, got = rollout(env_id, n, threads, 120)
    assert one.threads == 1 and many.threads == threads
    assert len(got) == len(ref) and len(ref) > 1 + 4 * 120  # some episodes ended and were reset
    for a, b in zip(ref, got):
        assert a.dtype == b.dtype and np.array_equal(a, b)


def test_thread_count_is_checked_and_capped():
    assert gairl.vector.make("CartPole-v1", 2, threads=8).threads == 2
    with pytest.raises(gairl.ConfigError, match="threads must be at least 1, got 0"):
        gairl.vector.make("CartPole-v1", 2, threads=0)
    vec = gairl.vector.make("CartPole-v1", 3, seed=0, threads=3)
    vec.reset()
    with pytest.raises(gairl.InvalidAction, match=r"\[1\]"):
        vec.step(np.array([0, 5, 1]))  # checked before any thread steps
    assert vec.step(np.array([0, 1, 1]))[0].shape == (3, 4)
