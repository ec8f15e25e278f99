"""gairl.serve from Python (python/gairl/serving.py): a session in the background whose presses
from Python are credited and logged as the page's (each on disk before it is acknowledged) and
reach H; a Python environment's scene() on the page; errors raised, not lost in the thread."""

import json
import time

import numpy as np
import pytest

import gairl
from corridor import Corridor
from test_data import TINY


def _first_frame(handle, part=None, timeout=60):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        frame = handle.last_frame()
        if frame is not None and (part is None or frame["part"] == part):
            return frame
        time.sleep(0.01)
    raise AssertionError("no frame was shown")


def test_presses_from_python_reach_the_web_log_and_h(tmp_path):
    overrides = dict(TINY, demo_episodes=1)
    overrides["hrn.updates_per_feedback"] = 100
    with gairl.serve(overrides=overrides, port=0, fps=100, credit="shown", minutes=0.15,
                     part1_share=0.5, out=tmp_path / "serve", exit_when_done=True) as s:
        assert s.url.startswith("http://127.0.0.1:") and "token=" in s.url and s.running
        web_log = tmp_path / "serve" / "run-0" / "feedback-web.jsonl"
        frame = _first_frame(s, part=1)
        acks = []
        for k in range(10):
            ack = s.press(-2, step_id=frame["id"] if k == 0 else None)
            acks.append(ack)
            # Acknowledged once the log holds it: the press is in the file already.
            assert len(gairl.load_feedback_log(web_log)) == k + 1
            time.sleep(0.025)
        assert [a["press"] for a in acks] == list(range(10))
        assert all(len(a["credited"]) == 1 for a in acks)  # credit "shown": the frame's step
        assert s.state()["feedback"]["presses"] == 10
        assert s.wait(timeout=120), "the session did not end"
    assert not s.running and s.state() == {"status": "ended"}
    summary = json.loads((tmp_path / "serve" / "run-0" / "summary.json").read_text())
    # Every press became one of H's labels on the pair it was shown with.
    assert summary["feedback"]["events"] == 10
    assert summary["feedback"]["labels"] == 10 and summary["feedback"]["unresolved"] == 0
    with pytest.raises(gairl.InvalidState, match="ended"):
        s.press(1)


def test_bad_presses_and_options_raise(tmp_path):
    with pytest.raises(gairl.ConfigError, match="nosuchkey"):
        gairl.serve(overrides={"nosuchkey": 1}, port=0, out=tmp_path / "bad")
    assert not (tmp_path / "bad").exists()
    with gairl.serve(watch="CartPole-v1", port=0, fps=100) as s:
        _first_frame(s)
        with pytest.raises(gairl.InvalidState, match="nothing to train"):
            s.press(1)
    with gairl.serve(overrides=TINY, port=0, fps=100, out=tmp_path / "run") as s:
        _first_frame(s)
        with pytest.raises(gairl.ConfigError, match="step_id"):
            s.press(1, step_id=10**12)


class SceneCorridor(Corridor):
    """The corridor with the drawing docs/python.md describes: cells as squares, the goal
    green, the agent a circle."""

    def scene(self):
        cells = [{"kind": "polygon", "fill": [0.2, 0.7, 0.3] if i == self.length - 1
                  else [0.9, 0.9, 0.9], "stroke": [0, 0, 0], "width": 0.02,
                  "points": [[i - 0.45, -0.45], [i + 0.45, -0.45], [i + 0.45, 0.45],
                             [i - 0.45, 0.45]]} for i in range(self.length)]
        agent = {"kind": "circle", "points": [[float(self.pos), 0.0]], "radius": 0.3,
                 "fill": [0.1, 0.3, 0.9], "label": "agent"}
        return {"view": [-0.5, self.length - 0.5, -1.0, 1.0], "background": [1, 1, 1],
                "shapes": cells + [agent]}


def test_a_python_environment_on_the_page_carries_its_scene():
    env = gairl.CustomEnv(SceneCorridor, id="SceneCorridor-v0", max_episode_steps=20)
    xs = set()
    with gairl.serve(env=env, watch=True, port=0, fps=100, episodes=5, exit_when_done=True) as s:
        _first_frame(s)
        for _ in range(40):
            frame = s.last_frame()
            if frame is None:  # the session ended
                break
            scene = frame["scene"]
            assert np.allclose(scene["view"], [-0.5, 7.5, -1.0, 1.0])
            assert len(scene["shapes"]) == 9
            agent = scene["shapes"][-1]
            assert agent["kind"] == "circle" and agent["label"] == "agent"
            x = agent["points"][0][0]
            assert x == int(x) and 0 <= x <= 7
            assert scene["shapes"][7]["fill"] == pytest.approx([0.2, 0.7, 0.3, 1.0])
            xs.add(x)
            time.sleep(0.01)
    assert len(xs) >= 2, "the scene follows the environment's state"


class BadSceneCorridor(Corridor):
    def scene(self):
        return {"view": [0, 1, 0, 1], "shapes": [{"kind": "triangle", "points": []}]}


def test_a_bad_scene_is_a_config_error_naming_the_field():
    env = gairl.CustomEnv(BadSceneCorridor, id="BadSceneCorridor-v0", max_episode_steps=20)
    s = gairl.serve(env=env, watch=True, port=0, fps=200, episodes=1, exit_when_done=True)
    s.wait(timeout=60)
    with pytest.raises(gairl.ConfigError, match=r"scene\(\)\.shapes\[0\]\.kind"):
        s.stop()
