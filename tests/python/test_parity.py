"""Python vs C++: the same episodes, step for step, bit for bit.

- The shipped reference rollouts (tests/data/reference/) replayed from Python equal what
  `gairl env replay` (C++) writes for them, for all seven ids; CartPole and MountainCar also
  reproduce Gymnasium's own recording to float32 rounding.
- Seeded episodes: `gairl demos record` (C++) runs a shipped demonstrator for seeds s, s+1;
  gairl.make + gairl.Policy from Python with reset(seed=s) give the same observations,
  actions, rewards and flags, read back with gairl.Dataset."""

import json

import numpy as np
import pytest

import gairl
from conftest import REPO, load_reference, reference_file

IDS = ["CartPole-v1", "MountainCar-v0", "LunarLander-v2", "LunarLanderContinuous-v2",
       "InvertedDoublePendulum-v4", "Hopper-v4", "HalfCheetah-v4"]


def replay_in_python(env, episode):
    """(reset_obs, [(obs, reward, terminated, truncated)]) of a recorded episode's actions."""
    obs, _ = env.reset(options={"replay": episode})
    steps = []
    for a in episode["actions"]:
        action = np.asarray(a, dtype=np.float32) if isinstance(a, list) else a
        o, r, te, tr, _ = env.step(action)
        steps.append((o, r, te, tr))
        if te or tr:
            break
    return obs, steps


@pytest.mark.parametrize("env_id", IDS)
def test_reference_replay_equals_cpp(env_id, cli, tmp_path):
    out = tmp_path / "replayed.json"
    cli("env", "replay", reference_file(env_id), "--out", out)
    with open(out, encoding="utf-8") as f:
        cpp = json.load(f)["episodes"]
    recorded = load_reference(env_id)["episodes"]
    env = gairl.make(env_id)
    assert len(cpp) == len(recorded) > 0
    for ep, want in zip(recorded, cpp):
        reset_obs, steps = replay_in_python(env, ep)
        assert np.array_equal(reset_obs, np.float32(want["reset_obs"]))
        assert len(steps) == want["length"]
        for k, (o, r, te, tr) in enumerate(steps):
            assert np.array_equal(o, np.float32(want["obs"][k])), f"step {k}"
            assert r == want["rewards"][k] and te == want["terminated"][k]
            assert tr == want["truncated"][k]


@pytest.mark.parametrize("env_id", ["CartPole-v1", "MountainCar-v0"])
def test_gymnasium_recording_reproduced_from_python(env_id):
    env = gairl.make(env_id)
    for ep in load_reference(env_id)["episodes"]:
        reset_obs, steps = replay_in_python(env, ep)
        np.testing.assert_allclose(reset_obs, ep["reset_obs"], rtol=0, atol=1e-6)
        assert len(steps) == ep["length"]
        obs = np.array([s[0] for s in steps])
        np.testing.assert_allclose(obs, np.array(ep["obs"]), rtol=0, atol=1e-6)
        assert [s[1] for s in steps] == ep["rewards"]
        assert [s[2] for s in steps] == ep["terminated"]
        assert [s[3] for s in steps] == ep["truncated"]


DEMONSTRATED = ["CartPole-v1", "MountainCar-v0", "LunarLander-v2", "InvertedDoublePendulum-v4",
                "Hopper-v4", "HalfCheetah-v4"]


@pytest.mark.parametrize("env_id", DEMONSTRATED)
def test_seeded_episodes_equal_cpp(env_id, cli, tmp_path):
    policy_dir = REPO / "data" / "demonstrators" / env_id / "optimal"
    cli("demos", "record", policy_dir, "--out", tmp_path / "d", "--episodes", 2, "--seed", 7,
        "--max-steps", 120)
    cpp = gairl.Dataset.load(tmp_path / "d")
    policy = gairl.Policy.load(policy_dir)
    env = gairl.make(env_id)
    for i, want in enumerate(cpp.episodes):
        obs, _ = env.reset(seed=7 + i)
        observations, actions, rewards, terms, truncs = [obs], [], [], [], []
        for t in range(120):
            a = policy.act(obs)
            obs, r, te, tr, _ = env.step(a)
            observations.append(obs)
            actions.append(a)
            rewards.append(r)
            terms.append(te)
            truncs.append(tr or (t == 119 and not te))
            if te or tr:
                break
        assert np.array_equal(np.stack(observations), want.observations)
        assert np.array_equal(np.array(actions), want.actions)
        assert np.array_equal(np.array(rewards), want.rewards)
        assert np.array_equal(np.array(terms), want.terminations)
        assert np.array_equal(np.array(truncs), want.truncations)
