"""A 1-D corridor written in Python with Gymnasium's Env API (tests/python/test_custom_env.py,
docs/python.md): cells 0 .. length-1, the agent starts in one of the first three (drawn from the
reset seed), actions 0 = left and 1 = right (a wall at cell 0), the goal is the last cell
(reward 1, terminated); `limit` steps without it end the episode truncated. The observation is
the position scaled to [0, 1]."""

import numpy as np

import gairl


class Corridor:
    metadata = {"render_modes": []}
    spec = None

    def __init__(self, length=8, limit=20):
        self.length, self.limit = length, limit
        self.observation_space = gairl.spaces.Box(0.0, 1.0, shape=(1,), dtype=np.float32)
        self.action_space = gairl.spaces.Discrete(2)
        self.rng = np.random.default_rng()
        self.pos, self.t = 0, 0

    def _obs(self):
        return np.array([self.pos / (self.length - 1)], dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        self.pos, self.t = int(self.rng.integers(0, 3)), 0
        return self._obs(), {}

    def step(self, action):
        if action not in (0, 1):
            raise ValueError(f"Corridor: action {action!r} is not 0 or 1")
        self.pos = max(0, self.pos - 1) if action == 0 else self.pos + 1
        self.t += 1
        terminated = self.pos == self.length - 1
        return self._obs(), float(terminated), terminated, self.t >= self.limit and not terminated, {}


def walk_right(obs):
    """The scripted demonstrator: always right."""
    return 1


class CorridorTeacher(gairl.FeedbackSource):
    """A scripted teacher: +1 for a step right, -1 for a step left, +N for the step that reaches
    the goal. Counts the steps it was shown."""

    def __init__(self, scale=2):
        self.scale, self.shown, self.part2 = scale, 0, False

    def feedback(self, obs, action, episode, step, info):
        self.shown += 1
        if info["terminated"]:
            return self.scale
        return 1 if action == 1 else -1

    def start_part2(self):
        self.part2 = True
