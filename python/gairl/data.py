"""Saved policies, demonstration datasets (Minari layout), the feedback log and whole runs."""

import dataclasses
import json
import os

import numpy as np

from . import _gairl, custom, spaces


class Policy:
    """A policy folder as gairl's agents save it (policy.json + model.safetensors).

    act(obs): the evaluation action (argmax / deterministic / mean) for one observation
    (shape (d,): an int or a float32 array) or a batch (shape (N, d): an int64 array (N,) or a
    float32 array (N, k)). q_values(obs) for DQN policies, mean_action(obs) for Gaussian ones."""

    def __init__(self, core):
        self._core = core
        self.observation_space = spaces.from_core(core.observation_space)
        self.action_space = spaces.from_core(core.action_space)

    @classmethod
    def load(cls, folder):
        return cls(_gairl.PolicyCore.load(os.fspath(folder)))

    def act(self, obs):
        return self._core.act(obs)

    def __call__(self, obs):
        return self._core.act(obs)

    def q_values(self, obs):
        return self._core.q_values(obs)

    def mean_action(self, obs):
        return self._core.mean_action(obs)

    def save(self, folder):
        self._core.save(os.fspath(folder))

    kind = property(lambda self: self._core.kind)  # "q_greedy", "deterministic", …
    algo = property(lambda self: self._core.algo)
    env_id = property(lambda self: self._core.env_id)
    extra = property(lambda self: self._core.extra)

    def __repr__(self):
        return f"<gairl.Policy {self.algo} {self.kind} on {self.env_id}>"


@dataclasses.dataclass
class EpisodeData:
    """One episode as Minari's EpisodeData holds it: observations (T+1, d) float32, actions
    (T,) int64 (Discrete) or (T, k) float32 (Box), rewards (T,) float64, terminations and
    truncations (T,) bool."""

    id: int
    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    terminations: np.ndarray
    truncations: np.ndarray
    infos: dict = dataclasses.field(default_factory=dict)

    @property
    def total_steps(self):
        return len(self.rewards)


class Dataset:
    """A Minari-layout dataset folder (data/main_data.hdf5 + data/metadata.json), read and
    validated by gairl's C++ reader. episodes: a list of EpisodeData; metadata: metadata.json."""

    def __init__(self, folder, raw):
        self.folder = os.fspath(folder)
        self.env_id = raw["env_id"]
        self.observation_space = spaces.from_core(raw["observation_space"])
        self.action_space = spaces.from_core(raw["action_space"])
        self.episodes = [EpisodeData(**e) for e in raw["episodes"]]
        with open(os.path.join(self.folder, "data", "metadata.json"), encoding="utf-8") as f:
            self.metadata = json.load(f)

    @classmethod
    def load(cls, folder):
        return cls(folder, _gairl.read_dataset(os.fspath(folder)))

    @staticmethod
    def write(folder, env_id, episodes, **info):
        """Writes episodes (EpisodeData or dicts with its fields) recorded on env_id as a
        dataset folder; info: dataset_id, algorithm_name, author, author_email,
        code_permalink, description. Returns the dataset read back."""
        rows = [dataclasses.asdict(e) if isinstance(e, EpisodeData) else dict(e)
                for e in episodes]
        _gairl.write_dataset(os.fspath(folder), env_id, rows, info)
        return Dataset.load(folder)

    @property
    def total_episodes(self):
        return len(self.episodes)

    @property
    def total_steps(self):
        return sum(e.total_steps for e in self.episodes)

    def __len__(self):
        return len(self.episodes)

    def __iter__(self):
        return iter(self.episodes)

    def __getitem__(self, i):
        return self.episodes[i]

    def iterate_episodes(self):
        return iter(self.episodes)

    def __repr__(self):
        return f"<gairl.Dataset {self.metadata.get('dataset_id')}: {len(self)} episodes>"


class FeedbackLog(list):
    """A feedback log (feedback.jsonl) as a list of event dicts (run, episode, step, value,
    source, time_given, time_received, weight, press, received_episode, received_step, and tag
    for gairl.serve's own source's presses); header, torn_tail and warning as gairl's loader
    reports them."""

    def __init__(self, loaded):
        super().__init__(loaded["events"])
        self.header = loaded["header"]
        self.torn_tail = loaded["torn_tail"]
        self.warning = loaded["warning"]


# The columns of load_feedback_log(path, as_array=True), in the events' order; the two strings
# ("run", "source", "tag") are sized to the longest value; "tag" is "" for events without one.
FEEDBACK_FIELDS = [("run", "U"), ("episode", np.int32), ("step", np.int32), ("value", np.float64),
                   ("source", "U"), ("time_given", np.float64), ("time_received", np.float64),
                   ("weight", np.float64), ("press", np.int64), ("received_episode", np.int32),
                   ("received_step", np.int32), ("tag", "U")]


class FeedbackArray(np.ndarray):
    """A feedback log as a NumPy structured array (one row per event, FEEDBACK_FIELDS), with
    the log's header, torn_tail and warning as attributes (kept by slices and views)."""

    def __array_finalize__(self, obj):
        for name in ("header", "torn_tail", "warning"):
            setattr(self, name, getattr(obj, name, None))


def _feedback_array(loaded):
    events = loaded["events"]
    dtype = []
    for name, kind in FEEDBACK_FIELDS:
        if kind == "U":
            kind = f"U{max([len(e.get(name, '')) for e in events], default=0) or 1}"
        dtype.append((name, kind))
    rows = [tuple(e.get(name, "") for name, _ in FEEDBACK_FIELDS) for e in events]
    out = np.array(rows, dtype=dtype).view(FeedbackArray)
    out.header, out.torn_tail, out.warning = (loaded["header"], loaded["torn_tail"],
                                              loaded["warning"])
    return out


def load_feedback_log(path, as_array=False):
    """A feedback log (feedback.jsonl): a FeedbackLog (a list of event dicts), or with
    as_array=True a FeedbackArray (a NumPy structured array, columns FEEDBACK_FIELDS). Both
    carry header, torn_tail and warning; a malformed log raises IoError naming file and line."""
    loaded = _gairl.load_feedback_log(os.fspath(path))
    return _feedback_array(loaded) if as_array else FeedbackLog(loaded)


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float, np.integer, np.floating)):
        return repr(v.item() if isinstance(v, np.generic) else v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"override value {v!r}: expected bool, number, str or list")


def run(config=None, overrides=None, out=None, jobs=1, progress=False, env=None, demos=None,
        feedback=None, resume=False):
    """`gairl run`: the whole GAIRL experiment of a TOML config (None: the built-in default)
    with overrides ({"alpha": 0.5, "part2.total_steps": 20000}, as --set), into the folder `out`
    (None: runs/{env}__gairl__{seed}__{time}). Returns summary.json's content plus "run_dir".
    The GIL is released while it trains. env: your own environment (a Gymnasium environment, a
    callable returning one, or a gairl.CustomEnv), registered for the run under its id; demos:
    a dataset folder (e.g. from gairl.demos.record); feedback: a gairl.FeedbackSource in place
    of the simulated trainer.

    progress: False (quiet), True (gairl's stage lines on stderr) or a callable
    progress(stage, steps, line) called with each progress line: an agent's curve evaluation
    gives its name ("gairl", "dqnd", "bc", …) and env steps, other lines their stage and None.
    Ctrl-C, or an exception raised by the callback, ends the run at its next progress line as a
    killed run ends, and is raised with .run_dir set: run(..., out=e.run_dir, resume=True)
    continues it (finished agents kept, the others from their last checkpoint); resume with
    other settings is refused (ConfigError naming the first key that differs)."""
    overrides = dict(overrides or {})
    if demos is not None:
        overrides["demos"] = os.fspath(demos)
    if feedback is not None:
        overrides["feedback.source"] = "external"
    if resume and out is None:
        raise ValueError("gairl.run: resume=True needs out (the folder to continue)")
    if not callable(progress):
        progress = bool(progress)
    with custom.registered(env) as env_id:
        if env_id is not None:
            overrides["env"] = env_id
        sets = [f"{k}={_toml_value(v)}" for k, v in overrides.items()]
        return _gairl.run("" if config is None else os.fspath(config), sets,
                          "" if out is None else os.fspath(out), int(jobs), progress,
                          feedback, bool(resume))
