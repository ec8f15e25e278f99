"""gairl.train and gairl.eval: `gairl train` and `gairl eval` as calls, with the GIL released
while C++ trains, a progress callback (or tqdm when importable), and Ctrl-C that stops at the
next checkpoint leaving a folder that train(resume=folder) continues."""

import os

from . import _gairl
from .data import Policy, _toml_value


def _tqdm_callback(unit="step"):
    try:
        import tqdm
    except ImportError:
        return None, None
    bar = tqdm.tqdm(total=0, unit=unit, dynamic_ncols=True)

    def update(done, total):
        bar.total = total
        bar.n = done
        bar.refresh()

    return update, bar


def _path(p):
    return "" if p is None else os.fspath(p)


def _env_id(env):
    """An id, or a gairl.make environment without task options (its id)."""
    if env is None or isinstance(env, str):
        return env or ""
    spec = getattr(env, "spec", None)
    options = {k: v for k, v in (getattr(spec, "kwargs", None) or {}).items() if k != "env_id"}
    if spec is None or options:
        raise ValueError(f"env: expected an environment id or gairl.make(id) without task "
                         f"options (give options through `overrides`), got {env!r}")
    return spec.id


def train(algo=None, env=None, steps=None, *, config=None, overrides=None, seed=None, out=None,
          demos=None, resume=None, checkpoint_every=None, progress=None):
    """`gairl train`: algo ("dqn", "td3", "trpo", "gail", "bc"; None: the config's or the
    resumed run's), env (an id, None: the config's), steps, a TOML config, overrides as --set
    ({"dqn.learning_rate": 1e-3}), seed, out (None: runs/{env}__{algo}__{seed}__{time}), demos
    (gail, bc), resume (a run folder to continue), checkpoint_every (env steps).

    progress: None or False (quiet), True (a tqdm bar when tqdm is importable, else gairl's
    progress line on stderr) or a callable progress(done, total), called at most every 0.1 s.
    An exception raised by it, or Ctrl-C, ends the training at its next checkpoint (every
    checkpoint_every steps) and is raised with .run_dir set: train(resume=e.run_dir) continues.
    Returns summary.json's content plus "run_dir"."""
    callback, bar, line = None, None, False
    if callable(progress):
        callback = progress
    elif progress:
        callback, bar = _tqdm_callback()
        line = callback is None
    if algo is None and resume is None and config is None:
        raise ValueError("gairl.train: give algo (one of "
                         f"{', '.join(_gairl.trainers())}), a config with `algo`, or resume")
    request = dict(algo=algo or "", env=_env_id(env), config=_path(config),
                   overrides=[f"{k}={_toml_value(v)}" for k, v in (overrides or {}).items()],
                   steps=-1 if steps is None else int(steps),
                   seed=None if seed is None else int(seed), out=_path(out), demos=_path(demos),
                   resume=_path(resume),
                   checkpoint_every=-1 if checkpoint_every is None else int(checkpoint_every),
                   progress_line=line)
    if not request["algo"] and (resume or config):
        request["algo"] = _algo_of(resume, config)
    try:
        return _gairl.train(request, callback)
    finally:
        if bar is not None:
            bar.close()


def _algo_of(resume, config):
    """The `algo` of a resumed run's config.toml or of a config file (as `gairl train`)."""
    import tomllib

    path = os.path.join(resume, "config.toml") if resume else os.fspath(config)
    with open(path, "rb") as f:
        algo = tomllib.load(f).get("algo")
    if not algo:
        raise _gairl.ConfigError(f"{path}: has no `algo`; give algo")
    return algo


def eval(policy, env=None, episodes=10, seed=0):
    """`gairl eval`: the policy's evaluation action (a gairl.Policy or a policy folder) for
    `episodes` episodes of env (an id or gairl.make(id, **options); None: the policy's own),
    episode i reset with seed + i. Returns {"episodes", "mean", "std", "returns", "lengths"}."""
    if not isinstance(policy, Policy):
        policy = Policy.load(policy)
    env_id, options = "", {}
    if isinstance(env, str):
        env_id = env
    elif env is not None:
        env_id = env.spec.id
        options = {k: v for k, v in (env.spec.kwargs or {}).items() if k != "env_id"}
    return _gairl.evaluate(policy._core, env_id, options, int(episodes), int(seed))
