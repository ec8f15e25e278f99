"""gairl.make's environments against Gymnasium 0.29's Env rules: signatures, dtypes, spaces,
seeding, terminated/truncated, errors."""

import inspect

import numpy as np
import pytest

import gairl

IDS = ["CartPole-v1", "MountainCar-v0", "LunarLander-v2", "LunarLanderContinuous-v2",
       "InvertedDoublePendulum-v4", "Hopper-v4", "HalfCheetah-v4"]
OBS_DIM = {"CartPole-v1": 4, "MountainCar-v0": 2, "LunarLander-v2": 8,
           "LunarLanderContinuous-v2": 8, "InvertedDoublePendulum-v4": 11, "Hopper-v4": 11,
           "HalfCheetah-v4": 17}
ACTIONS = {"CartPole-v1": 2, "MountainCar-v0": 3, "LunarLander-v2": 4,
           "LunarLanderContinuous-v2": (2,), "InvertedDoublePendulum-v4": (1,),
           "Hopper-v4": (3,), "HalfCheetah-v4": (6,)}
LIMITS = {"CartPole-v1": 500, "MountainCar-v0": 200, "LunarLander-v2": 1000,
          "LunarLanderContinuous-v2": 1000, "InvertedDoublePendulum-v4": 1000,
          "Hopper-v4": 1000, "HalfCheetah-v4": 1000}


def test_every_id_is_listed():
    assert sorted(gairl.env_ids()) == sorted(IDS)


def test_reset_and_step_signatures_follow_gymnasium():
    reset = inspect.signature(gairl.GairlEnv.reset).parameters
    assert list(reset) == ["self", "seed", "options"]
    assert all(reset[p].kind is inspect.Parameter.KEYWORD_ONLY for p in ("seed", "options"))
    assert all(reset[p].default is None for p in ("seed", "options"))
    assert list(inspect.signature(gairl.GairlEnv.step).parameters) == ["self", "action"]


@pytest.mark.parametrize("env_id", IDS)
def test_spaces_spec_and_dtypes(env_id):
    env = gairl.make(env_id)
    obs_space, act_space = env.observation_space, env.action_space
    assert isinstance(obs_space, gairl.spaces.Box)
    assert obs_space.shape == (OBS_DIM[env_id],) and obs_space.dtype == np.float32
    want = ACTIONS[env_id]
    if isinstance(want, int):
        assert isinstance(act_space, gairl.spaces.Discrete) and act_space.n == want
    else:
        assert isinstance(act_space, gairl.spaces.Box) and act_space.shape == want
        assert act_space.dtype == np.float32 and np.all(act_space.low < act_space.high)
    assert env.spec.id == env_id and env.spec.max_episode_steps == LIMITS[env_id]
    assert "render_modes" in env.metadata and env.render_mode is None

    obs, info = env.reset(seed=5)
    assert isinstance(obs, np.ndarray) and obs.dtype == np.float32 and obs.shape == obs_space.shape
    assert info == {} and obs_space.contains(obs)
    act_space.seed(5)
    obs, reward, terminated, truncated, info = env.step(act_space.sample())
    assert obs.dtype == np.float32 and obs.shape == obs_space.shape
    assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
    assert info == {}
    env.close()
    env.close()  # idempotent


def rollout(env, seed, steps, action_seed=0, reset_seed=True):
    """Observations, rewards and flags of `steps` steps of seeded random actions."""
    env.action_space.seed(action_seed)
    obs, _ = env.reset(seed=seed) if reset_seed else env.reset()
    out = [obs]
    for _ in range(steps):
        obs, r, term, trunc, _ = env.step(env.action_space.sample())
        out.append(np.append(obs, [r, term, trunc]))
        if term or trunc:
            break
    return out


@pytest.mark.parametrize("env_id", IDS)
def test_seeding_is_deterministic(env_id):
    a, b = gairl.make(env_id), gairl.make(env_id)
    ra, rb = rollout(a, 11, 60), rollout(b, 11, 60)
    assert len(ra) == len(rb) and all(np.array_equal(x, y) for x, y in zip(ra, rb))
    # reset() without a seed continues each environment's own stream identically
    ca, cb = rollout(a, None, 30, reset_seed=False), rollout(b, None, 30, reset_seed=False)
    assert all(np.array_equal(x, y) for x, y in zip(ca, cb))
    assert not np.array_equal(gairl.make(env_id).reset(seed=1)[0],
                              gairl.make(env_id).reset(seed=2)[0])


def test_first_unseeded_reset_draws_fresh_entropy():
    starts = {tuple(gairl.make("CartPole-v1").reset()[0]) for _ in range(5)}
    assert len(starts) == 5


def test_terminated_and_truncated():
    env = gairl.make("CartPole-v1")
    env.reset(seed=0)
    for t in range(500):  # always pushing right: the pole falls within a few dozen steps
        _, _, term, trunc, _ = env.step(1)
        if term:
            break
    assert term and not trunc and t < 100
    with pytest.raises(gairl.InvalidState, match="without reset"):
        env.step(0)
    env = gairl.make("MountainCar-v0")
    env.reset(seed=0)
    flags = [env.step(1)[2:4] for _ in range(200)]  # no push: never reaches the flag
    assert flags[-1] == (False, True) and all(f == (False, False) for f in flags[:-1])


def test_bad_input_raises_named_errors():
    with pytest.raises(gairl.ConfigError, match="unknown environment id 'Nope-v0'.*CartPole-v1"):
        gairl.make("Nope-v0")
    with pytest.raises(gairl.ConfigError, match="colour"):
        gairl.make("CartPole-v1", colour="red")
    with pytest.raises(ValueError, match="render_mode"):
        gairl.make("CartPole-v1", render_mode="human")
    env = gairl.make("CartPole-v1")
    with pytest.raises(gairl.InvalidState, match="before reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(gairl.InvalidAction, match="CartPole-v1 action"):
        env.step(2)
    with pytest.raises(gairl.InvalidAction, match="integer"):
        env.step(0.5)
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"foo": 1})
    hopper = gairl.make("Hopper-v4")
    hopper.reset(seed=0)
    with pytest.raises(gairl.InvalidAction, match=r"shape \(3,\)"):
        hopper.step(np.zeros(2, dtype=np.float32))
    with pytest.raises(gairl.InvalidAction):
        hopper.step(np.array([0.0, np.nan, 0.0], dtype=np.float32))
    assert issubclass(gairl.ConfigError, gairl.Error) and issubclass(gairl.Error, RuntimeError)


def test_task_options_reach_the_environment():
    paper = gairl.make("MountainCar-v0", reward="paper")
    plain = gairl.make("MountainCar-v0")
    paper.reset(seed=3)
    plain.reset(seed=3)
    assert plain.step(2)[1] == -1.0 and paper.step(2)[1] != -1.0
    assert paper.spec.kwargs["reward"] == "paper"
    with pytest.raises(gairl.ConfigError, match="'reward' must be one of"):
        gairl.make("MountainCar-v0", reward="nice")


def test_spaces_sample_contains_seed():
    box = gairl.make("Hopper-v4").action_space
    box.seed(3)
    a = [box.sample() for _ in range(5)]
    box.seed(3)
    assert all(np.array_equal(x, box.sample()) for x in a)
    assert all(box.contains(x) and x.dtype == np.float32 for x in a)
    assert not box.contains(np.full(3, 2.0, dtype=np.float32))
    assert not box.contains(np.zeros(4, dtype=np.float32))
    disc = gairl.make("LunarLander-v2").action_space
    disc.seed(1)
    s = [disc.sample() for _ in range(50)]
    assert set(int(x) for x in s) == {0, 1, 2, 3}
    assert disc.contains(3) and not disc.contains(4) and not disc.contains(1.0)


def test_register_envs_with_or_without_gymnasium():
    if not gairl.spaces.HAVE_GYMNASIUM:
        with pytest.raises(ImportError, match="needs gymnasium"):
            gairl.register_envs()
        return
    import gymnasium

    assert "gairl/CartPole-v1" in gairl.register_envs()
    env = gymnasium.make("gairl/MountainCar-v0", reward="paper")
    obs, _ = env.reset(seed=4)
    assert np.array_equal(obs, gairl.make("MountainCar-v0").reset(seed=4)[0])
    assert env.spec.max_episode_steps == 200
