"""gairl.demos.record: demonstrations recorded from any environment as a dataset folder that
gairl's loaders read (gairl.run(demos=...), `gairl run` with demos = "...", gairl.Dataset.load)."""

import numpy as np

from . import _gairl, custom
from .data import Dataset


def _episode(env, policy_fn, seed, limit, what):
    obs, _ = env.reset(seed=seed)
    observations, actions, rewards, terminations, truncations = [obs], [], [], [], []
    while True:
        action = policy_fn(obs)
        obs, reward, terminated, truncated, _ = env.step(action)
        truncated = bool(truncated) or (limit is not None and len(actions) + 1 >= limit)
        observations.append(obs)
        actions.append(action)
        rewards.append(reward)
        terminations.append(bool(terminated))
        truncations.append(truncated and not terminated)
        if terminated or truncated:
            break
        if len(actions) >= 100_000:
            raise _gairl.ConfigError(f"{what}: an episode ran 100000 steps without ending; give "
                                     f"the environment a time limit (max_episode_steps)")
    return {"observations": np.asarray(observations, dtype=np.float32),
            "actions": np.asarray(actions), "rewards": np.asarray(rewards, dtype=np.float64),
            "terminations": np.asarray(terminations), "truncations": np.asarray(truncations)}


def record(env, policy_fn, episodes, out, seed=0, **info):
    """Runs policy_fn(obs) -> action for `episodes` episodes (episode i: reset(seed=seed + i))
    on env (a Gymnasium environment, a callable returning one, or a gairl.CustomEnv for its id
    and time limit) and writes them as a Minari-layout dataset folder `out` recorded on the
    env's id. info: dataset_id, algorithm_name, author, author_email, code_permalink,
    description. Nothing is written when an episode does not fit the spaces. Returns the
    dataset read back."""
    if int(episodes) < 1:
        raise _gairl.ConfigError(f"episodes must be at least 1, got {episodes}")
    spec = custom.as_custom_env(env)
    env = spec.make()
    rows = [_episode(env, policy_fn, int(seed) + i, spec.max_episode_steps, spec.id)
            for i in range(int(episodes))]
    with spec.registered() as env_id:
        info.setdefault("algorithm_name", getattr(policy_fn, "__name__", "policy_fn"))
        return Dataset.write(out, env_id, rows, **info)
