"""gairl.vector: batched stepping in C++ equals num_envs single environments under Gymnasium
0.29's autoreset rules."""

import numpy as np
import pytest

import gairl


def single_env_reference(env_id, seeds, actions):
    """What Gymnasium's SyncVectorEnv over gairl.make(env_id) environments returns."""
    envs = [gairl.make(env_id) for _ in seeds]
    obs = np.stack([e.reset(seed=s)[0] for e, s in zip(envs, seeds)])
    steps = []
    for batch in actions:
        rows, rewards, terms, truncs, finals = [], [], [], [], []
        for e, a in zip(envs, batch):
            o, r, te, tr, _ = e.step(a)
            finals.append(o if te or tr else None)
            if te or tr:
                o, _ = e.reset()
            rows.append(o)
            rewards.append(r)
            terms.append(te)
            truncs.append(tr)
        steps.append((np.stack(rows), np.array(rewards), np.array(terms), np.array(truncs),
                      finals))
    return obs, steps


@pytest.mark.parametrize("env_id", ["CartPole-v1", "LunarLanderContinuous-v2"])
def test_vector_equals_single_envs_with_autoreset(env_id):
    n, steps = 6, 150
    vec = gairl.vector.make(env_id, n, seed=40)
    assert vec.num_envs == n and vec.observation_space.shape == (n, vec.single_observation_space.shape[0])
    vec.action_space.seed(2)
    actions = [vec.action_space.sample() for _ in range(steps)]
    obs0, ref = single_env_reference(env_id, [40 + i for i in range(n)], actions)
    obs, info = vec.reset()
    assert info == {} and obs.dtype == np.float32 and np.array_equal(obs, obs0)
    ended = 0
    for a, (r_obs, r_rew, r_term, r_trunc, r_final) in zip(actions, ref):
        obs, rew, term, trunc, info = vec.step(a)
        assert obs.dtype == np.float32 and rew.dtype == np.float64
        assert term.dtype == np.bool_ and trunc.dtype == np.bool_
        assert np.array_equal(obs, r_obs) and np.array_equal(rew, r_rew)
        assert np.array_equal(term, r_term) and np.array_equal(trunc, r_trunc)
        done = term | trunc
        if not done.any():
            assert info == {}
            continue
        ended += int(done.sum())
        assert np.array_equal(info["_final_observation"], done)
        assert np.array_equal(info["_final_info"], done)
        for i in range(n):
            if done[i]:
                assert np.array_equal(info["final_observation"][i], r_final[i])
                assert info["final_info"][i] == {}
            else:
                assert info["final_observation"][i] is None and info["final_info"][i] is None
    assert ended > 0  # the test saw autoresets


def test_vector_seeding():
    a, b = gairl.vector.make("Hopper-v4", 3), gairl.vector.make("Hopper-v4", 3)
    assert np.array_equal(a.reset(seed=9)[0], b.reset(seed=[9, 10, 11])[0])
    one = gairl.make("Hopper-v4").reset(seed=10)[0]
    assert np.array_equal(a.reset(seed=9)[0][1], one)
    unseeded = {tuple(gairl.vector.make("CartPole-v1", 2).reset()[0][0]) for _ in range(4)}
    assert len(unseeded) == 4
    with pytest.raises(ValueError, match="3 seeds"):
        a.reset(seed=[1, 2])


def test_vector_bad_actions_change_nothing():
    vec = gairl.vector.make("CartPole-v1", 4, seed=0)
    vec.reset()
    ref = gairl.vector.make("CartPole-v1", 4, seed=0)
    ref.reset()
    with pytest.raises(gairl.InvalidAction, match=r"\[2\]"):
        vec.step(np.array([0, 1, 2, 0]))
    with pytest.raises(gairl.InvalidAction, match=r"shape \(4,\)"):
        vec.step(np.array([0, 1]))
    with pytest.raises(gairl.InvalidAction, match="integer"):
        vec.step(np.array([0.0, 1.0, 0.0, 1.0]))
    act = np.array([1, 0, 1, 0])
    assert np.array_equal(vec.step(act)[0], ref.step(act)[0])
    box = gairl.vector.make("Hopper-v4", 2, seed=0)
    box.reset()
    with pytest.raises(gairl.InvalidAction, match=r"shape \(2, 3\)"):
        box.step(np.zeros((2, 2), dtype=np.float32))
    with pytest.raises(gairl.ConfigError, match="num_envs"):
        gairl.vector.make("CartPole-v1", 0)


def test_vector_step_returns_fresh_arrays_and_info():
    """The arrays of one step are not overwritten by the next (no shared output buffers); an
    ended episode's final observation is its own float32 array, the two masks separate arrays."""
    vec = gairl.vector.make("CartPole-v1", 8, seed=3)
    vec.reset()
    first = vec.step(np.ones(8, dtype=np.int64))
    kept = [np.array(a, copy=True) for a in first[:4]]
    info = {}
    for _ in range(60):  # pushing right ends every episode within 60 steps
        *_, info = vec.step(np.ones(8, dtype=np.int64))
        if info:
            break
    assert all(np.array_equal(a, b) for a, b in zip(first[:4], kept))
    assert info, "no episode ended"
    done = info["_final_observation"]
    assert done.dtype == np.bool_ and done.shape == (8,)
    assert info["_final_info"] is not done and np.array_equal(info["_final_info"], done)
    finals = info["final_observation"]
    assert finals.dtype == object and finals.shape == (8,)
    for i in np.flatnonzero(done):
        f = finals[i]
        assert f.dtype == np.float32 and f.shape == (4,) and f.base is None
        assert abs(f[0]) > 2.4 or abs(f[2]) > 12 * 2 * np.pi / 360  # it really ended
    assert all(finals[i] is None for i in np.flatnonzero(~done))


def test_vector_actions_beyond_int_range_raise():
    vec = gairl.vector.make("CartPole-v1", 2, seed=0)
    vec.reset()
    with pytest.raises(gairl.InvalidAction, match=r"actions\[1\]: index 4294967297 is outside"):
        vec.step(np.array([0, 2**32 + 1]))
    env = gairl.make("CartPole-v1")
    env.reset(seed=0)
    with pytest.raises(gairl.InvalidAction, match="expected an integer"):
        env.step(2**40)
    with pytest.raises(gairl.InvalidAction, match="expected an integer"):
        env.step(True)
    assert env.step(np.int64(1))[0].dtype == np.float32
