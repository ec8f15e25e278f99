"""Your own environment and feedback on the live page (docs/python.md, "On the live page"): a
Python environment without scene() shows its render() frames (downscaled past 256 px, sent as a
PNG in the frame message); a bad render() is an error naming it; a Python gairl.FeedbackSource
given to gairl.serve presses beside the page, its presses logged with its tag and learnt by H;
a source that raises ends the session with an error naming it."""

import base64
import json
import struct
import time
import zlib

import numpy as np
import pytest

import gairl
from corridor import Corridor


def _png_pixels(png_b64):
    """The (H, W, 3) pixels of the page's PNG (8-bit RGB, filter 0 rows: what gairl writes)."""
    data = base64.b64decode(png_b64)
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, size = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
        assert crc == zlib.crc32(kind + body)
        if kind == b"IHDR":
            size = struct.unpack(">IIBBBBB", body)
            assert size[2:] == (8, 2, 0, 0, 0)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height = size[0], size[1]
    rows = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(height, 1 + 3 * width)
    assert (rows[:, 0] == 0).all()
    return rows[:, 1:].reshape(height, width, 3)


def _frames(handle, n, timeout=30):
    """The scenes of n distinct frames sent to the page."""
    seen, end = {}, time.monotonic() + timeout
    while len(seen) < n and time.monotonic() < end:
        frame = handle.last_frame()
        if frame is not None:
            seen[frame["id"]] = frame
        time.sleep(0.005)
    assert len(seen) >= n, f"{len(seen)} frames shown"
    return list(seen.values())


class RenderCorridor(Corridor):
    """The corridor drawn only by render(): a 40 x 80 grey strip, the agent's cell red, the
    goal's green."""

    render_mode = "rgb_array"

    def __init__(self, scale=1, dtype=np.uint8, shape=None, frame=None):
        super().__init__()
        self.scale, self.dtype, self.shape, self.frame = scale, dtype, shape, frame

    def render(self):
        if self.frame is not None:
            return self.frame
        frame = np.full((40, 80, 3), 200, np.uint8)
        frame[:, 70:80] = (0, 160, 0)
        frame[:, 10 * self.pos:10 * self.pos + 10] = (220, 20, 20)
        frame = frame.repeat(self.scale, 0).repeat(self.scale, 1)
        if self.shape is not None:
            frame = frame[..., 0].reshape(self.shape)
        return frame.astype(self.dtype)


def test_render_frames_reach_the_page_as_pngs():
    env = gairl.CustomEnv(RenderCorridor, id="RenderCorridor-v0", max_episode_steps=20)
    with gairl.serve(env=env, watch=True, port=0, fps=200, episodes=5) as s:
        frames = _frames(s, 5)
    positions = set()
    for frame in frames:
        scene = frame["scene"]
        assert scene["image"]["width"] == 80 and scene["image"]["height"] == 40
        assert scene["view"] == [0.0, 80.0, 0.0, 40.0] and scene["shapes"] == []
        px = _png_pixels(scene["image"]["png"])
        assert px.shape == (40, 80, 3)
        agent = [c for c in range(8) if tuple(px[5, 10 * c + 5]) == (220, 20, 20)]
        assert len(agent) == 1, agent
        positions.add(agent[0])
        if agent[0] != 7:
            assert tuple(px[20, 75]) == (0, 160, 0)  # the goal cell
        others = [c for c in range(7) if c != agent[0]]
        assert all(tuple(px[30, 10 * c + 2]) == (200, 200, 200) for c in others)
    assert len(positions) >= 2, "the frames follow the environment"


def test_large_frames_are_downscaled_to_256_pixels():
    env = gairl.CustomEnv(lambda: RenderCorridor(scale=8), id="BigRenderCorridor-v0",
                          max_episode_steps=20)
    with gairl.serve(env=env, watch=True, port=0, fps=200, episodes=1) as s:
        (frame,) = _frames(s, 1)
    image = frame["scene"]["image"]
    # 320 x 640 shrunk by 3 (the smallest factor bringing 640 to <= 256): 107 x 214.
    assert (image["height"], image["width"]) == (107, 214)
    px = _png_pixels(image["png"])
    assert px.shape == (107, 214, 3)
    assert tuple(px[50, 210]) == (0, 160, 0)  # inside the goal cell: the block mean is exact


@pytest.mark.parametrize("options,pattern", [
    (dict(dtype=np.float32),
     r"BadRender-v0: render\(\) returned an array of shape \(40, 80, 3\) and dtype float32; "
     r"expected an \(H, W, 3\) uint8 array"),
    (dict(shape=(40, 80)), r"render\(\) returned an array of shape \(40, 80\) and dtype uint8"),
    (dict(frame=np.zeros((5000, 2, 3), np.uint8)),
     r"render\(\): a frame of 5000 x 2 pixels; expected 1 to 4096 on each side"),
    (dict(frame="not a frame"), r"render\(\) returned 'not a frame'; expected an \(H, W, 3\)"),
])
def test_a_bad_render_is_an_error_naming_it(options, pattern):
    env = gairl.CustomEnv(lambda: RenderCorridor(**options), id="BadRender-v0",
                          max_episode_steps=20)
    s = gairl.serve(env=env, watch=True, port=0, fps=200, episodes=1, exit_when_done=True)
    assert s.wait(timeout=60)
    with pytest.raises(gairl.ConfigError, match=pattern):
        s.stop()


def test_render_mode_none_shows_no_frames_instead_of_failing():
    class Quiet(RenderCorridor):
        render_mode = None

    env = gairl.CustomEnv(Quiet, id="QuietCorridor-v0", max_episode_steps=20)
    with gairl.serve(env=env, watch=True, port=0, fps=200, episodes=1) as s:
        (frame,) = _frames(s, 1)
    assert "image" not in frame["scene"] and frame["scene"]["shapes"] == []


# CartPole-v1 with the built-in demonstrations and budgets of a few seconds.
QUICK = {"demos": "builtin", "gail.total_steps": 512, "gail.g_steps": 1,
         "gail.trpo.timesteps_per_batch": 256, "part2.total_steps": 300,
         "part2.learning_starts": 100, "dqn.buffer_size": 1000, "dqn.net.hidden": [16, 16],
         "eval.final_episodes": 1, "eval.test_runs": 1, "eval.curve_freq": 300,
         "eval.curve_episodes": 1, "feedback.train_every": 20, "hrn.updates_per_feedback": 2}


class Teacher(gairl.FeedbackSource):
    """+1 on every third step shown, -2 when the pole falls; remembers what it pressed."""

    name = "scripted-teacher"

    def __init__(self):
        self.presses, self.part2 = [], False

    def feedback(self, obs, action, episode, step, info):
        assert obs.shape == (4,) and action in (0, 1) and info["next_obs"].shape == (4,)
        value = -2 if info["terminated"] else (1 if step % 3 == 0 else None)
        if value is not None:
            self.presses.append((episode, step, value))
        return value

    def start_part2(self):
        self.part2 = True


@pytest.mark.parametrize("pace", ["display", "session"])
def test_a_feedback_source_presses_beside_the_page(tmp_path, pace):
    teacher = Teacher()
    out = tmp_path / "serve"
    with gairl.serve(overrides=QUICK, port=0, fps=1000 if pace == "display" else 200, pace=pace,
                     minutes=0.04, credit="shown", out=out, exit_when_done=True,
                     feedback=teacher) as s:
        frame = None
        while frame is None:
            frame = s.last_frame()
            time.sleep(0.005)
        person = s.press(1, step_id=frame["id"])  # a press from the page's side, beside it
        assert s.wait(timeout=120), "the session did not end"
    log = gairl.load_feedback_log(out / "run-0" / "feedback-web.jsonl")
    tagged = [e for e in log if e.get("tag") == "scripted-teacher"]
    assert [(e["episode"], e["step"], e["value"]) for e in tagged] == teacher.presses
    assert len(teacher.presses) > 10 and all(e["source"] == "simulated" for e in tagged)
    untagged = [e for e in log if "tag" not in e]
    assert [e["press"] for e in untagged] == [person["press"]] and untagged[0]["source"] == "person"
    assert sorted(e["press"] for e in log) == list(range(len(log)))  # one numbering
    summary = json.loads((out / "run-0" / "summary.json").read_text())
    # The presses the run took (all but those on its last steps) are H's labels, each on the
    # pair it was shown with (credit "shown": one step each).
    taken = summary["feedback"]["events"]
    assert summary["feedback"]["labels"] == taken and summary["feedback"]["unresolved"] == 0
    assert len(log) - 3 <= taken <= len(log), (taken, len(log))
    assert teacher.part2
    arr = gairl.load_feedback_log(out / "run-0" / "feedback-web.jsonl", as_array=True)
    assert list(arr["tag"]).count("scripted-teacher") == len(tagged)


class Boom(gairl.FeedbackSource):
    def feedback(self, obs, action, episode, step, info):
        if step == 3:
            raise ValueError("the teacher broke")
        return None


def test_a_raising_source_ends_the_session_naming_it(tmp_path):
    s = gairl.serve(overrides=QUICK, port=0, fps=500, pace="display", out=tmp_path / "serve",
                    feedback=Boom())
    assert s.wait(timeout=60), "the session did not end"
    with pytest.raises(gairl.InvalidState,
                       match=r"feedback source Boom failed on episode 0 step 3: "
                             r"ValueError: the teacher broke"):
        s.stop()


def test_a_feedback_source_needs_a_training_session():
    with pytest.raises(gairl.ConfigError, match="expected a gairl.FeedbackSource"):
        gairl.serve(watch="CartPole-v1", port=0, feedback=object())
    with pytest.raises(gairl.ConfigError, match="scripted-teacher: a feedback source trains"):
        gairl.serve(watch="CartPole-v1", port=0, feedback=type("Teacher", (Teacher,), {})())
