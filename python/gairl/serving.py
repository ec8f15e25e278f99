"""gairl.serve: `gairl serve` running in the background of a Python session, with a handle that
gives the page's address, its state and the frames it was sent, and takes key presses from
Python as the page's own (docs/python.md)."""

import contextlib

from . import _gairl, custom
from .data import _toml_value
from .training import _path


class ServeHandle:
    """A running `gairl serve` (from gairl.serve). Use it as a context manager, or call stop()."""

    def __init__(self, options, registration):
        self._stack = contextlib.ExitStack()
        self._stack.enter_context(registration)  # a Python environment stays registered
        try:
            self._core = _gairl.ServeHandle(options)
        except BaseException:
            self._stack.close()
            raise

    @property
    def url(self):
        """The page's address with the session token."""
        return self._core.url

    @property
    def port(self):
        return self._core.port

    @property
    def running(self):
        """False once the session has ended (stop(), exit_when_done, episodes)."""
        return self._core.running

    def state(self):
        """GET /api/state: status, counts, part, metrics (a dict); {"status": "ended"} after."""
        return self._core.state()

    def last_frame(self):
        """The last frame sent to the page (a dict: id, episode, step, scene, …), or None."""
        return self._core.last_frame()

    def press(self, value, step_id=None):
        """A key press, as the page's POST /api/feedback: value (+N, +1, -1, -N of the task's
        feedback scale) on the frame step_id (None: the last frame sent), credited as a page
        press is (serve's credit) and returned once the run's feedback-web.jsonl holds it on
        disk. Returns the acknowledgement (press index, credited steps, counts)."""
        return self._core.press(float(value), None if step_id is None else int(step_id))

    def wait(self, timeout=None):
        """Waits until the session ends by itself (exit_when_done, episodes; None: no limit);
        True when it has."""
        return self._core.wait(-1.0 if timeout is None else float(timeout))

    def stop(self):
        """Ends the session (as Ctrl-C does for `gairl serve`) and waits for it; raises the
        run's error if it failed. The run folder is left as Ctrl-C leaves it."""
        try:
            self._core.stop()
        finally:
            self._stack.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
        return False

    def __repr__(self):
        return f"<gairl.ServeHandle {self.url} {'running' if self.running else 'ended'}>"


def serve(config=None, overrides=None, *, env=None, bind="127.0.0.1", port=8765, fps=15,
          pace="session", minutes=10, part1_share=0.4, wait_start=False, out=None, resume=None,
          replay=None, watch=None, simulated=False, credit="deep_tamer", max_watchers=32,
          episodes=0, exit_when_done=False, seed=0, feedback=None):
    """`gairl serve` in the background: the keyword arguments are ServeOptions' fields
    (src/gairl/server/serve.h; `gairl serve --help`), overrides a dict as --set. env: your own
    environment (a Gymnasium environment, a factory or a gairl.CustomEnv) trained and shown on
    the page, registered for as long as the session runs; its scene() (if any) is what the page
    draws (or its render() frames, with render_mode="rgb_array"). feedback: a
    gairl.FeedbackSource asked on every shown step beside the page; its presses are credited,
    logged (tagged with its `name`, else its class name) and trained on as the page's. port=0
    takes a free port. Returns a ServeHandle once the page is served."""
    if feedback is not None and not callable(getattr(feedback, "feedback", None)):
        raise _gairl.ConfigError(f"gairl.serve feedback: expected a gairl.FeedbackSource (an "
                                 f"object with feedback(obs, action, episode, step, info)), "
                                 f"got {feedback!r}")
    overrides = dict(overrides or {})
    registration = custom.registered(env)
    env_id = None if env is None else custom.as_custom_env(env).id
    if env_id is not None:
        if watch is not None:
            watch = env_id
        else:
            overrides["env"] = env_id
    options = dict(config=_path(config), bind=bind, port=int(port), fps=float(fps), pace=pace,
                   minutes=float(minutes), part1_share=float(part1_share),
                   wait_start=bool(wait_start), out=_path(out), resume=_path(resume),
                   replay=_path(replay), watch=watch or "", simulated=bool(simulated),
                   credit=credit, max_watchers=int(max_watchers), episodes=int(episodes),
                   exit_when_done=bool(exit_when_done), seed=int(seed), feedback=feedback,
                   overrides=[f"{k}={_toml_value(v)}" for k, v in overrides.items()])
    return ServeHandle(options, registration)
