"""gairl from Python: the environments with Gymnasium's API (one, or a batch stepped in C++),
saved policies, demonstration datasets, the feedback log, whole GAIRL runs, sweeps and reports,
and the live page (gairl.serve). docs/python.md.

    import gairl
    env = gairl.make("CartPole-v1")
    obs, info = env.reset(seed=0)
"""

import os as _os

from . import _gairl
# A pip-installed gairl carries the live page's files and the MuJoCo models in gairl/share/
# (setup.py); the C++ data lookup searches there after $GAIRL_DATA_DIR (src/gairl/core/paths.h).
_gairl.add_data_root(_os.path.join(_os.path.dirname(_os.path.abspath(__file__)), "share"))

from . import custom, demos, spaces, vector
from ._gairl import (ConfigError, Error, InvalidAction, InvalidState, IoError, ShapeError,
                     TrainingDiverged, env_ids)
from .data import (Dataset, EpisodeData, FeedbackArray, FeedbackLog, Policy, load_feedback_log,
                   run)
from .custom import CustomEnv, FeedbackSource
from .envs import GairlEnv, make, register_envs
from .experiment import report, sweep
from .serving import ServeHandle, serve
from .training import eval, train  # gairl.eval is `gairl eval` (shadows the builtin here only)

__version__ = "0.1.0"

__all__ = ["ConfigError", "CustomEnv", "Dataset", "EpisodeData", "Error", "FeedbackArray",
           "FeedbackLog", "FeedbackSource", "GairlEnv", "InvalidAction", "InvalidState", "IoError",
           "Policy", "ServeHandle", "ShapeError", "TrainingDiverged", "custom", "demos", "env_ids", "eval",
           "load_feedback_log", "make", "register_envs", "report", "run", "serve", "spaces", "sweep", "train",
           "vector"]
