"""Your own environment and your own feedback (docs/python.md, "Your own environment").

A Python object with Gymnasium's Env API (reset(seed=) -> (obs, info), step(a) -> (obs, reward,
terminated, truncated, info), a Box observation_space of shape (d,), a Box or Discrete
action_space) is registered under an id for the length of a call, as a C++ environment that
calls back into Python; gairl's trainers and the whole pipeline then make it by id.
"""

import contextlib
import copy

import numpy as np

from . import _gairl


class FeedbackSource:
    """Your own feedback source for gairl.run(feedback=...): subclass it and override feedback().

    gairl calls feedback(obs, action, episode, step, info) on every shown step of the
    feedback-trained agent (Part 1's generator, then Part 2's agent), with the observation the
    action was chosen in, the action (an int, or a float32 array), the episode and the 0-based
    step inside it, and info = {"next_obs", "reward", "terminated", "truncated", "shown_time",
    "run"}. It returns the presses given now: None (or 0) for none, a value (+N, +1, -1, -N with
    N the task's feedback_scale) for a press on this step, a dict {"value", "episode", "step",
    "weight"} for a press on an earlier shown step, or a list of these. start_part2() is
    called when the run moves on to Part 2. `origin` is the log's source field."""

    origin = "simulated"  # or "person"

    def feedback(self, obs, action, episode, step, info):
        return None

    def start_part2(self):
        pass


def _space_info(space, what):
    """The C++ side's description of a Gymnasium space: Discrete (start 0) or a 1-D Box."""
    if hasattr(space, "n") and not hasattr(space, "low"):
        if int(getattr(space, "start", 0)) != 0:
            raise _gairl.ConfigError(f"{what}: Discrete spaces must start at 0, got start={space.start}")
        return {"kind": "discrete", "n": int(space.n)}
    if hasattr(space, "low") and hasattr(space, "high") and len(getattr(space, "shape", ())) == 1:
        return {"kind": "box", "low": np.asarray(space.low, dtype=np.float32),
                "high": np.asarray(space.high, dtype=np.float32)}
    raise _gairl.ConfigError(f"{what}: expected a Discrete space or a Box of shape (d,), got {space!r}")


class CustomEnv:
    """A Python environment and the facts gairl needs beside it.

    env: an environment instance (each C++ environment gets a copy.deepcopy of it) or a callable
    returning a fresh one (a class, a lambda). id: the name runs and datasets use (default the
    env's spec.id, else its class name; letters, digits, '.', '_', '-'). max_episode_steps: the
    time limit (default spec.max_episode_steps, else none: the env ends its episodes).
    feedback_scale: N of R_h in {+N, +1, -1, -N}. alpha: the default alpha of
    c_gairl = c_gail + alpha*H."""

    def __init__(self, env, id=None, max_episode_steps=None, feedback_scale=2, alpha=1.0):
        if not isinstance(env, type) and hasattr(env, "step") and hasattr(env, "reset"):
            self._make, probe = (lambda: copy.deepcopy(env)), env
        elif callable(env):  # a class or another factory
            self._make, probe = env, env()
        else:
            raise _gairl.ConfigError(f"env: expected a Gymnasium environment or a callable "
                                     f"returning one, got {env!r}")
        spec = getattr(probe, "spec", None)
        cls = type(probe)
        self.id = id or getattr(spec, "id", None) or cls.__name__
        if max_episode_steps is None:
            max_episode_steps = getattr(spec, "max_episode_steps", None)
        self.observation_space = probe.observation_space
        self.action_space = probe.action_space
        self._info = {
            "observation_space": _space_info(probe.observation_space, f"{self.id} observation_space"),
            "action_space": _space_info(probe.action_space, f"{self.id} action_space"),
            "max_episode_steps": int(max_episode_steps or 0),
            "reward_threshold": float(getattr(spec, "reward_threshold", None) or 0.0),
            "feedback_scale": int(feedback_scale),
            "alpha": float(alpha),
            "entry_point": f"{cls.__module__}:{cls.__qualname__}",
        }
        act = self._info["action_space"]
        if act["kind"] == "box" and not (np.isfinite(act["low"]).all() and np.isfinite(act["high"]).all()):
            raise _gairl.ConfigError(f"{self.id} action_space: a Box action space needs finite bounds")

    @property
    def max_episode_steps(self):
        return self._info["max_episode_steps"] or None

    def make(self):
        """A fresh environment, checked to have the registered spaces."""
        env = self._make()
        for name in ("observation_space", "action_space"):
            got, want = _space_info(getattr(env, name), f"{self.id} {name}"), self._info[name]
            same = got.keys() == want.keys() and all(np.array_equal(got[k], want[k]) for k in got)
            if not same:
                raise _gairl.ConfigError(f"{self.id}: a new environment's {name} is "
                                         f"{getattr(env, name)!r}, not the first one's")
        return env

    @contextlib.contextmanager
    def registered(self):
        """Registers the environment under self.id for the with-block; yields the id."""
        handle = _gairl.CustomEnvHandle(self.make, self.id, self._info)
        try:
            yield self.id
        finally:
            handle.close()


def as_custom_env(env):
    """A CustomEnv as it is, anything else wrapped with CustomEnv's defaults."""
    return env if isinstance(env, CustomEnv) else CustomEnv(env)


def registered(env):
    """A with-block in which `env` (None: nothing) is registered; yields its id or None."""
    return as_custom_env(env).registered() if env is not None else contextlib.nullcontext()


def time_env_steps(env_id, steps, seed=0):
    """Random-action steps/s of a registered or built-in id stepped from C++ (benchmarks)."""
    return _gairl.time_env_steps(env_id, int(steps), int(seed))
