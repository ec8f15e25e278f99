"""Observation and action spaces: gymnasium.spaces' Box, Discrete and MultiDiscrete when gymnasium
is importable, otherwise small classes with the same attributes and methods (shape, dtype, low,
high, n, nvec, sample(), contains(), seed()) following Gymnasium 0.29's rules."""

import numpy as np

try:
    import gymnasium  # noqa: F401  (optional)
    from gymnasium.spaces import Box, Discrete, MultiDiscrete

    HAVE_GYMNASIUM = True
except ImportError:
    HAVE_GYMNASIUM = False

    class _Space:
        def __init__(self, shape, dtype, seed=None):
            self.shape = tuple(shape)
            self.dtype = np.dtype(dtype)
            self._np_random = None
            if seed is not None:
                self.seed(seed)

        @property
        def np_random(self):
            if self._np_random is None:
                self.seed()
            return self._np_random

        def seed(self, seed=None):
            """Seeds sample(); returns [seed] as Gymnasium does (a fresh seed when None)."""
            if seed is None:
                seed = int(np.random.SeedSequence().entropy)
            self._np_random = np.random.default_rng(seed)
            return [seed]

        def __contains__(self, x):
            return self.contains(x)

    class Box(_Space):
        """Box(low, high, shape=None, dtype=np.float32, seed=None)."""

        def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
            if shape is None:
                shape = np.shape(low) if np.ndim(low) > 0 else np.shape(high)
            super().__init__(shape, dtype, seed)
            self.low = np.full(self.shape, low, dtype=self.dtype)
            self.high = np.full(self.shape, high, dtype=self.dtype)
            self.bounded_below = -np.inf < self.low
            self.bounded_above = self.high < np.inf

        def is_bounded(self, manner="both"):
            below, above = bool(np.all(self.bounded_below)), bool(np.all(self.bounded_above))
            return {"both": below and above, "below": below, "above": above}[manner]

        def sample(self):
            """Uniform where bounded on both sides, exponential tails where bounded on one,
            normal where unbounded (Gymnasium's rule)."""
            rng = self.np_random
            out = np.empty(self.shape, dtype=np.float64)
            both = self.bounded_below & self.bounded_above
            lo_only = self.bounded_below & ~self.bounded_above
            hi_only = ~self.bounded_below & self.bounded_above
            free = ~self.bounded_below & ~self.bounded_above
            out[free] = rng.normal(size=free[free].shape)
            out[lo_only] = rng.exponential(size=lo_only[lo_only].shape) + self.low[lo_only]
            out[hi_only] = self.high[hi_only] - rng.exponential(size=hi_only[hi_only].shape)
            out[both] = rng.uniform(low=self.low[both], high=self.high[both])
            return np.clip(out, self.low, self.high).astype(self.dtype)

        def contains(self, x):
            if not isinstance(x, np.ndarray):
                try:
                    x = np.asarray(x, dtype=self.dtype)
                except (ValueError, TypeError):
                    return False
            return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape
                        and np.all(x >= self.low) and np.all(x <= self.high))

        def __repr__(self):
            return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

        def __eq__(self, other):
            return (isinstance(other, Box) and self.shape == other.shape
                    and self.dtype == other.dtype and np.array_equal(self.low, other.low)
                    and np.array_equal(self.high, other.high))

    class Discrete(_Space):
        """Discrete(n, seed=None, start=0): the integers start … start + n - 1."""

        def __init__(self, n, seed=None, start=0):
            super().__init__((), np.int64, seed)
            self.n = np.int64(n)
            self.start = np.int64(start)

        def sample(self):
            return np.int64(self.start + self.np_random.integers(self.n))

        def contains(self, x):
            if isinstance(x, (int, np.integer)) and not isinstance(x, bool):
                v = int(x)
            elif (isinstance(x, np.ndarray) and x.shape == ()
                  and np.issubdtype(x.dtype, np.integer)):
                v = int(x)
            else:
                return False
            return bool(self.start <= v < self.start + self.n)

        def __repr__(self):
            return f"Discrete({self.n})"

        def __eq__(self, other):
            return isinstance(other, Discrete) and self.n == other.n and self.start == other.start

    class MultiDiscrete(_Space):
        """MultiDiscrete(nvec): one Discrete(nvec[i]) per entry (a batch of Discrete actions)."""

        def __init__(self, nvec, dtype=np.int64, seed=None):
            self.nvec = np.array(nvec, dtype=dtype, copy=True)
            super().__init__(self.nvec.shape, dtype, seed)

        def sample(self):
            return (self.np_random.random(self.nvec.shape) * self.nvec).astype(self.dtype)

        def contains(self, x):
            if isinstance(x, (list, tuple)):
                x = np.array(x)
            return bool(isinstance(x, np.ndarray) and x.shape == self.shape
                        and np.issubdtype(x.dtype, np.integer)
                        and np.all(0 <= x) and np.all(x < self.nvec))

        def __repr__(self):
            return f"MultiDiscrete({self.nvec})"

        def __eq__(self, other):
            return isinstance(other, MultiDiscrete) and np.array_equal(self.nvec, other.nvec)


def from_core(d):
    """The space of a C++ description ({"kind": "discrete", "n"} or {"kind": "box", low, high})."""
    if d["kind"] == "discrete":
        return Discrete(int(d["n"]))
    return Box(low=d["low"], high=d["high"], dtype=np.float32)


def batch(space, n):
    """n copies of `space` stacked, as gymnasium.vector.utils.batch_space makes them."""
    if isinstance(space, Discrete):
        return MultiDiscrete(np.full((n,), space.n, dtype=np.int64))
    return Box(low=np.tile(space.low, (n, 1)), high=np.tile(space.high, (n, 1)), dtype=space.dtype)
