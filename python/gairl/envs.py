"""gairl.make(id, **options): gairl's C++ environments with Gymnasium 0.29's Env API."""

import dataclasses

import numpy as np

from . import _gairl, spaces

if spaces.HAVE_GYMNASIUM:
    import gymnasium

    _EnvBase = gymnasium.Env
else:
    _EnvBase = object

ENTRY_POINT = "gairl.envs:GairlEnv"


@dataclasses.dataclass
class EnvSpec:
    """The registry facts of an id (the fields of gymnasium.envs.registration.EnvSpec that
    gairl's environments have); gymnasium's own EnvSpec when gymnasium is importable."""

    id: str
    entry_point: str = ENTRY_POINT
    reward_threshold: float = None
    max_episode_steps: int = None
    kwargs: dict = dataclasses.field(default_factory=dict)


def _make_spec(core_spec, options):
    fields = dict(id=core_spec["id"], entry_point=ENTRY_POINT,
                  reward_threshold=core_spec["reward_threshold"],
                  max_episode_steps=core_spec["max_episode_steps"],
                  kwargs=dict(env_id=core_spec["id"], **options))
    if spaces.HAVE_GYMNASIUM:
        return gymnasium.envs.registration.EnvSpec(**fields)
    return EnvSpec(**fields)


# Gymnasium 0.29's metadata["render_fps"] and default frame size of each task, (fps, width,
# height): classic control and Box2D draw 600 x 400, MuJoCo 480 x 480 at 1 / dt frames per second.
RENDER_FACTS = {"CartPole-v1": (50, 600, 400), "MountainCar-v0": (30, 600, 400),
                "LunarLander-v2": (50, 600, 400), "LunarLanderContinuous-v2": (50, 600, 400),
                "InvertedDoublePendulum-v4": (20, 480, 480), "Hopper-v4": (125, 480, 480),
                "HalfCheetah-v4": (20, 480, 480)}
RENDER_MODES = ["rgb_array"]


def _fresh_seed():
    return int(np.random.SeedSequence().entropy) % (1 << 64)


class GairlEnv(_EnvBase):
    """One C++ environment. reset(seed=s) seeds the environment's generator as the C++ Env does
    (`gairl` commands give the same episode for the same seed); reset() without a seed continues
    its stream, and the first reset() without one seeds it from fresh entropy (Gymnasium's rule).
    reset(options={"replay": episode}) starts from a recorded reference episode
    (tests/data/reference/README.md) instead. Observations are float32 arrays."""

    metadata = {"render_modes": RENDER_MODES}

    def __init__(self, env_id, render_mode=None, width=None, height=None, **options):
        if render_mode not in (None, *RENDER_MODES):
            raise ValueError(f"{env_id}: render_mode {render_mode!r} is not supported; "
                             f"expected None or one of {RENDER_MODES}")
        self._core = _gairl.EnvCore(env_id, options)
        fps, default_w, default_h = RENDER_FACTS.get(env_id, (30, 600, 400))
        self.width = default_w if width is None else int(width)
        self.height = default_h if height is None else int(height)
        self.metadata = {"render_modes": RENDER_MODES, "render_fps": fps}
        self.observation_space = spaces.from_core(self._core.observation_space)
        self.action_space = spaces.from_core(self._core.action_space)
        self.spec = _make_spec(self._core.spec, options)
        self.render_mode = render_mode
        self._seeded = False

    def reset(self, *, seed=None, options=None):
        if spaces.HAVE_GYMNASIUM:
            super().reset(seed=seed)  # seeds self.np_random, as gymnasium.Env expects
        options = dict(options or {})
        replay = options.pop("replay", None)
        if options:
            raise ValueError(f"{self.spec.id}: unknown reset option(s) {sorted(options)}; "
                             "the only option is 'replay' (a recorded episode)")
        if replay is not None:
            obs = self._core.reset_replay(replay)
        else:
            if seed is None and not self._seeded:
                seed = _fresh_seed()
            if seed is not None and not 0 <= int(seed) < (1 << 64):
                raise ValueError(f"{self.spec.id}: seed must be in [0, 2**64), got {seed}")
            obs = self._core.reset(None if seed is None else int(seed))
        self._seeded = True
        return obs, {}

    def step(self, action):
        return self._core.step(action)  # (obs, reward, terminated, truncated, {}) from C++

    def render(self):
        """With render_mode="rgb_array": the current state as the live page draws it, a
        (height, width, 3) uint8 array (width x height: Gymnasium's frame size for the task
        unless given to make()); None without a render mode."""
        if self.render_mode is None:
            return None
        return self._core.render_rgb(self.width, self.height)

    def close(self):
        """Nothing to release (the C++ environment is freed with the object)."""

    @property
    def unwrapped(self):
        return self

    def __repr__(self):
        return f"<GairlEnv {self.spec.id}>"


def make(env_id, **options):
    """The environment `env_id` (one of gairl.env_ids()) with task options, e.g.
    gairl.make("MountainCar-v0", reward="paper"). Unknown ids and options raise
    gairl.ConfigError naming them."""
    return GairlEnv(env_id, **options)


def register_envs():
    """Registers every id with gymnasium as "gairl/<id>" (gymnasium.make("gairl/CartPole-v1")).
    Returns the registered ids. Needs gymnasium."""
    if not spaces.HAVE_GYMNASIUM:
        raise ImportError("gairl.register_envs() needs gymnasium, which is not importable; "
                          "gairl.make(id) works without it")
    ids = []
    for env_id in _gairl.env_ids():
        spec = _gairl.EnvCore(env_id, {}).spec
        name = "gairl/" + env_id
        if name not in gymnasium.registry:
            gymnasium.register(id=name, entry_point=ENTRY_POINT, kwargs={"env_id": env_id},
                               max_episode_steps=spec["max_episode_steps"],
                               reward_threshold=spec["reward_threshold"])
        ids.append(name)
    return ids
