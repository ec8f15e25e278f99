"""Your own environment in gairl: a Python Gymnasium environment stepped by the C++ side
(python/bindings_custom_env.cc), demonstrations recorded from it, a Python feedback source, and
GAIRL trained on it through gairl.run (docs/python.md, "Your own environment")."""

import json

import numpy as np
import pytest

import gairl
from corridor import Corridor, CorridorTeacher, walk_right


def rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs.tolist()]
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        out.append((obs.tolist(), reward, terminated, truncated))
        if terminated or truncated:
            obs, _ = env.reset()
            out.append(obs.tolist())
    return out


def test_python_env_is_stepped_through_cpp_with_seeded_episodes():
    custom = gairl.CustomEnv(Corridor, id="Corridor-v0")
    actions = [1, 0, 1, 1, 1, 1, 1, 1, 1, 0, 1] * 4
    with custom.registered() as env_id:
        assert env_id == "Corridor-v0"
        env = gairl.make(env_id)  # the C++ Env that calls back into Corridor
        assert env.observation_space.shape == (1,) and env.action_space.n == 2
        first = rollout(env, 3, actions)
        assert rollout(env, 3, actions) == first  # reset(seed=) gives the same episodes
        assert rollout(gairl.make(env_id), 3, actions) == first
        starts = {tuple(rollout(env, s, [])[0]) for s in range(20)}
        assert len(starts) == 3  # the seed reaches Corridor's own generator: all three cells
        # Every step is Corridor's: the reward at the goal, then the time limit's truncation.
        ends = [r for r in first if isinstance(r, tuple) and (r[2] or r[3])]
        assert ends and all(r[1] == 1.0 and r[2] and not r[3] for r in ends)
        with pytest.raises(gairl.InvalidAction, match="Discrete\\(2\\)"):
            env.step(2)  # checked by the C++ side before Corridor sees it
    with pytest.raises(gairl.ConfigError, match="unknown environment id 'Corridor-v0'"):
        gairl.make("Corridor-v0")  # the registration ends with the with-block


def test_only_a_seeded_reset_hands_the_python_env_a_seed():
    seeds = []

    class Recording(Corridor):
        def reset(self, *, seed=None, options=None):
            seeds.append(seed)
            return super().reset(seed=seed, options=options)

    with gairl.CustomEnv(Recording, id="Recording-v0").registered() as env_id:
        env = gairl.make(env_id)
        for seed in (5, None, None, 5, 6):
            env.reset(seed=seed)
    assert seeds[1:3] == [None, None]  # reset() continues the Python environment's stream
    assert seeds[0] == seeds[3] != seeds[4] and isinstance(seeds[0], int)


def test_a_time_limit_and_an_instance_copied_per_environment():
    corridor = Corridor(length=50)
    custom = gairl.CustomEnv(corridor, id="LongCorridor-v0", max_episode_steps=5)
    with custom.registered() as env_id:
        env = gairl.make(env_id)
        env.reset(seed=0)
        results = [env.step(1) for _ in range(5)]
        assert [r[3] for r in results] == [False] * 4 + [True]  # truncated by gairl's limit
        assert env.spec.max_episode_steps == 5
    assert corridor.t == 0  # each C++ environment stepped its own deep copy


class _Broken(Corridor):
    def __init__(self, mode):
        super().__init__()
        self.mode = mode

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        if self.mode == "four":
            return obs, reward, terminated, info
        if self.mode == "shape":
            return np.zeros(3, dtype=np.float32), reward, terminated, truncated, info
        if self.mode == "nan":
            return np.array([np.nan], dtype=np.float32), reward, terminated, truncated, info
        if self.mode == "reward":
            return obs, "much", terminated, truncated, info
        raise KeyError("the environment's own error")


@pytest.mark.parametrize("mode,error,pattern", [
    ("four", gairl.InvalidState, r"Broken-four: step\(\) must return \(obs, reward, terminated, truncated, info\)"),
    ("shape", gairl.ShapeError, r"Broken-shape: step\(\) returned the observation .*Box"),
    ("nan", gairl.InvalidState, r"Broken-nan: step\(\) returned a non-finite observation"),
    ("reward", gairl.InvalidState, r"Broken-reward: step\(\) returned the reward 'much'"),
    ("raise", KeyError, "the environment's own error"),
])
def test_a_misbehaving_environment_gives_a_clear_error(mode, error, pattern):
    with gairl.CustomEnv(lambda: _Broken(mode), id=f"Broken-{mode}").registered() as env_id:
        env = gairl.make(env_id)
        env.reset(seed=0)
        with pytest.raises(error, match=pattern):
            env.step(1)


def test_registration_refuses_bad_ids_spaces_and_duplicates():
    with pytest.raises(gairl.ConfigError, match="'CartPole-v1' is a built-in task's"):
        gairl.CustomEnv(Corridor, id="CartPole-v1").registered().__enter__()
    with pytest.raises(gairl.ConfigError, match="'my corridor'.*letters, digits"):
        gairl.CustomEnv(Corridor, id="my corridor").registered().__enter__()
    with gairl.CustomEnv(Corridor, id="Twice-v0").registered():
        with pytest.raises(gairl.ConfigError, match="'Twice-v0' is registered already"):
            gairl.CustomEnv(Corridor, id="Twice-v0").registered().__enter__()

    class Image(Corridor):
        def __init__(self):
            super().__init__()
            self.observation_space = gairl.spaces.Box(0, 1, shape=(2, 2), dtype=np.float32)

    with pytest.raises(gairl.ConfigError, match="Image observation_space: expected a Discrete space or a Box of shape \\(d,\\)"):
        gairl.CustomEnv(Image)
    with pytest.raises(gairl.ConfigError, match="env: expected a Gymnasium environment"):
        gairl.CustomEnv(42)


class _Pendulumish:
    """A Box-action environment that records the actions it receives."""

    metadata = {}
    spec = None

    def __init__(self):
        self.observation_space = gairl.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.action_space = gairl.spaces.Box(-0.5, 0.5, shape=(1,), dtype=np.float32)
        self.received = []

    def reset(self, *, seed=None, options=None):
        return np.zeros(2, dtype=np.float32), {}

    def step(self, action):
        self.received.append(np.array(action))
        return np.zeros(2, dtype=np.float32), 0.0, False, False, {}


def test_box_actions_reach_the_environment_inside_its_bounds():
    made = []

    def make():
        made.append(_Pendulumish())
        return made[-1]

    with gairl.CustomEnv(make, id="Box-v0").registered() as env_id:
        env = gairl.make(env_id)
        env.reset(seed=0)
        env.step(np.array([2.0], dtype=np.float32))
        env.step(np.array([-0.25], dtype=np.float32))
    got = made[-1].received
    assert got[0].dtype == np.float32 and got[0].tolist() == [0.5] and got[1].tolist() == [-0.25]


def test_cpp_steps_the_python_env_at_a_measurable_rate():
    with gairl.CustomEnv(Corridor, id="Timed-v0").registered() as env_id:
        rate = gairl.custom.time_env_steps(env_id, 2000)
    assert rate > 1000  # steps/s; bench/python_custom_env_bench.py measures it properly


def test_demos_record_writes_a_dataset_gairl_reads(tmp_path):
    d = gairl.demos.record(gairl.CustomEnv(Corridor, id="Corridor-v0"), walk_right, 4,
                           tmp_path / "demos", seed=10, author="tests")
    assert len(d) == 4
    again = gairl.Dataset.load(tmp_path / "demos")
    for ep in again:
        steps = len(ep.actions)
        assert ep.observations.shape == (steps + 1, 1) and ep.observations.dtype == np.float32
        assert ep.actions.tolist() == [1] * steps
        assert ep.terminations.tolist() == [False] * (steps - 1) + [True]
        assert ep.rewards.tolist() == [0.0] * (steps - 1) + [1.0]
        assert ep.observations[-1, 0] == 1.0 and 5 <= steps <= 7  # from cells 0..2 to cell 7
    with open(tmp_path / "demos" / "data" / "metadata.json", encoding="utf-8") as f:
        meta = json.load(f)
    assert json.loads(meta["env_spec"])["entry_point"] == "corridor:Corridor"
    assert meta["author"] == "tests" and meta["algorithm_name"] == "walk_right"


def test_demos_record_writes_nothing_for_a_bad_policy(tmp_path):
    class Wide(Corridor):
        def step(self, action):
            return super().step(min(int(action), 1))

    with pytest.raises(gairl.ShapeError, match=r"actions\[0\] = 5 is not an index of Discrete\(2\)"):
        gairl.demos.record(Wide, lambda obs: 5, 2, tmp_path / "bad")
    assert not (tmp_path / "bad").exists()
    with pytest.raises(gairl.ConfigError, match="episodes must be at least 1"):
        gairl.demos.record(Corridor, walk_right, 0, tmp_path / "none")
