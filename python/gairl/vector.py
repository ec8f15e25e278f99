"""gairl.vector.make(id, num_envs, seed=…): num_envs copies of one task stepped together in C++
(the GIL released while they step), returning stacked NumPy arrays, with Gymnasium 0.29's
autoreset: an environment whose episode ends is reset within the same step() call, the
observation returned for it is the new episode's first, and info holds the last one."""

import numpy as np

from . import _gairl, spaces
from .envs import _fresh_seed, _make_spec


class VectorEnv:
    """Like gymnasium.vector.SyncVectorEnv over gairl.make(id) environments.

    step(actions) -> (obs (N, d) float32, rewards (N,) float64, terminated (N,) bool,
    truncated (N,) bool, info); when some episodes ended, info holds "final_observation" and
    "final_info" (object arrays: the ended episode's last observation and info at those indices,
    None elsewhere) and the masks "_final_observation" and "_final_info"."""

    def __init__(self, env_id, num_envs, seed=None, threads=1, **options):
        self._core = _gairl.VectorCore(env_id, int(num_envs), options, int(threads))
        self.num_envs = self._core.num_envs
        self.threads = self._core.threads
        self.single_observation_space = spaces.from_core(self._core.observation_space)
        self.single_action_space = spaces.from_core(self._core.action_space)
        self.observation_space = spaces.batch(self.single_observation_space, self.num_envs)
        self.action_space = spaces.batch(self.single_action_space, self.num_envs)
        self.spec = _make_spec(self._core.spec, options)
        self.metadata = {"render_modes": [], "autoreset": True}
        self.closed = False
        self._seed = seed
        self._seeded = False
        if seed is not None:
            self.action_space.seed(int(seed))

    def _seeds(self, seed):
        n = self.num_envs
        if seed is None and not self._seeded:
            seed = self._seed if self._seed is not None else _fresh_seed()
        if seed is None:
            return [None] * n
        if isinstance(seed, (int, np.integer)):
            return [int(seed) + i for i in range(n)]
        seeds = [None if s is None else int(s) for s in seed]
        if len(seeds) != n:
            raise ValueError(f"{self.spec.id}: reset needs {n} seeds (one per environment), "
                             f"got {len(seeds)}")
        return seeds

    def reset(self, *, seed=None, options=None):
        """seed: None, an int (environment i gets seed + i) or one seed per environment."""
        if options:
            raise ValueError(f"{self.spec.id}: the vector environment takes no reset options")
        obs = self._core.reset(self._seeds(seed))
        self._seeded = True
        return obs, {}

    def step(self, actions):
        # The whole step, info included, is built in C++ (python/bindings.cc, PyVectorCore).
        return self._core.step(actions)

    def close(self):
        self.closed = True

    def __repr__(self):
        return f"<gairl.vector.VectorEnv {self.spec.id} x {self.num_envs}>"


def make(env_id, num_envs, seed=None, threads=1, **options):
    """num_envs environments `env_id` with task options; `seed` seeds the first reset() that
    gets no seed (environment i with seed + i) and action_space. threads > 1 steps them on that
    many threads (at most num_envs; environment i always on the same one), with results equal
    to threads=1's."""
    return VectorEnv(env_id, num_envs, seed=seed, threads=threads, **options)
