"""gairl.sweep and gairl.report: `gairl sweep` and `gairl report` as calls (the same library
functions; docs/python.md). The sweep's worker processes are gairl/_sweep_worker.py, so no
gairl executable is needed."""

import os
import sys

from . import _gairl
from .training import _path, _tqdm_callback


def _worker_program():
    return [sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                         "_sweep_worker.py")]


def sweep(config, *, profile="", out=None, tasks=None, jobs=1, threads_per_run=0, cores=0,
          oversubscribe=False, progress=None, log=None):
    """`gairl sweep CONFIG` run locally: every run of the grid that has not finished, `jobs`
    worker processes at a time, each on `threads_per_run` threads (0: cores / jobs), within
    `cores` (0: those available). profile="fast": the config's [fast] profile; out: the folder
    of the run folders (None: the config's); tasks: only these labels (["CO", "MC"]).

    progress: None/False (quiet), True (a tqdm bar over the runs when tqdm is importable), or a
    callable progress(ended, total) (runs skipped, done or failed so far). log: a callable
    log(line) for the sweep's progress lines (None: sys.stderr unless a tqdm bar is shown).
    Ctrl-C, or an exception raised by a callback, stops the sweep: its running runs are ended
    (SIGTERM) and left resumable, and the exception is raised with .sweep_dir set; the same call
    again skips the finished runs and continues the others. Returns {"name", "sweep_dir", "plan",
    "done", "skipped", "failed", "runs": [{"name", "dir", "outcome", "detail", "wall_s",
    "resumed"}]}; a failed run is reported there (outcome "failed"), not raised."""
    callback, bar = None, None
    if callable(progress):
        callback = progress
    elif progress:
        callback, bar = _tqdm_callback(unit="run")
    if log is None:
        log = bar.write if bar is not None else (lambda line: print(line, file=sys.stderr))
    request = dict(config=_path(config), profile=profile or "", out=_path(out),
                   tasks=list(tasks or []), jobs=int(jobs), threads_per_run=int(threads_per_run),
                   cores=int(cores), oversubscribe=bool(oversubscribe), program=_worker_program())
    try:
        return _gairl.sweep(request, callback, log)
    finally:
        if bar is not None:
            bar.close()


def report(*dirs, out=None):
    """`gairl report DIR…`: the finished runs at or below the folders aggregated over seeds into
    the paper's figures (SVG; PNG when rsvg-convert is found), index.html and report.json, in
    `out` (None: FIRST_DIR/report). Returns {"report": report.json's content, "report_dir",
    "html", "json", "svg", "png", "runs_read", "unfinished", "incomplete"}."""
    if len(dirs) == 1 and isinstance(dirs[0], (list, tuple)):
        dirs = tuple(dirs[0])
    return _gairl.report([os.fspath(d) for d in dirs], _path(out))
