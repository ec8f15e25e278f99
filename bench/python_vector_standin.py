"""A stand-in for Gymnasium's SyncVectorEnv over CartPole-v1, written here because gymnasium
cannot be installed on this machine (no Debian package, no package index): a pure-Python
CartPole-v1 with the equations and constants of Gymnasium 0.29's classic_control/cartpole.py
(Euler integration, tau 0.02, force 10, 12° and 2.4 limits, 500-step time limit), our own code,
stepped by a loop shaped like SyncVectorEnv.step (each env stepped in turn, an ended episode
reset at once with its last observation in info, the observations np.stack-ed). It leaves out
gymnasium.make's wrappers (OrderEnforcing, PassiveEnvChecker), so it is, if anything, faster
than the real thing. bench/python_bench.py times it; tests/python/test_vector_standin.py checks
it against gairl's CartPole-v1."""

import math

import numpy as np


class StandInCartPole:
    gravity, masscart, masspole, length, force_mag, tau = 9.8, 1.0, 0.1, 0.5, 10.0, 0.02
    theta_threshold = 12 * 2 * math.pi / 360
    x_threshold = 2.4
    max_episode_steps = 500

    def __init__(self):
        self.total_mass = self.masspole + self.masscart
        self.polemass_length = self.masspole * self.length
        self.rng = np.random.default_rng()
        self.state, self.t = None, 0

    def reset(self, seed=None):
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        self.state = tuple(self.rng.uniform(-0.05, 0.05, size=4))
        self.t = 0
        return np.array(self.state, dtype=np.float32), {}

    def step(self, action):
        x, x_dot, theta, theta_dot = self.state
        force = self.force_mag if action == 1 else -self.force_mag
        cos, sin = math.cos(theta), math.sin(theta)
        temp = (force + self.polemass_length * theta_dot**2 * sin) / self.total_mass
        theta_acc = (self.gravity * sin - cos * temp) / (
            self.length * (4.0 / 3.0 - self.masspole * cos**2 / self.total_mass))
        x_acc = temp - self.polemass_length * theta_acc * cos / self.total_mass
        x = x + self.tau * x_dot
        x_dot = x_dot + self.tau * x_acc
        theta = theta + self.tau * theta_dot
        theta_dot = theta_dot + self.tau * theta_acc
        self.state = (x, x_dot, theta, theta_dot)
        self.t += 1
        terminated = bool(x < -self.x_threshold or x > self.x_threshold
                          or theta < -self.theta_threshold or theta > self.theta_threshold)
        truncated = self.t >= self.max_episode_steps and not terminated
        return np.array(self.state, dtype=np.float32), 1.0, terminated, truncated, {}


class StandInSyncVector:
    """SyncVectorEnv's step loop over `envs` (Gymnasium 0.29's autoreset)."""

    def __init__(self, envs):
        self.envs = envs

    def reset(self, seed=0):
        obs = [env.reset(seed=seed + i)[0] for i, env in enumerate(self.envs)]
        return np.stack(obs), {}

    def step(self, actions):
        n = len(self.envs)
        observations, infos = [], {}
        rewards = np.zeros(n, dtype=np.float64)
        terminated = np.zeros(n, dtype=np.bool_)
        truncated = np.zeros(n, dtype=np.bool_)
        for i, (env, action) in enumerate(zip(self.envs, actions)):
            obs, rewards[i], terminated[i], truncated[i], info = env.step(action)
            if terminated[i] or truncated[i]:
                final_obs, final_info = obs, info
                obs, info = env.reset()
                infos.setdefault("final_observation", np.full(n, None, dtype=object))[i] = final_obs
                infos.setdefault("final_info", np.full(n, None, dtype=object))[i] = final_info
            observations.append(obs)
        return np.stack(observations), rewards, terminated, truncated, infos
