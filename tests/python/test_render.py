"""render_mode="rgb_array": the scene the live page draws, rasterised in C++ to (H, W, 3) uint8."""

import numpy as np
import pytest

import gairl

FRAME = {"CartPole-v1": (400, 600, 50), "MountainCar-v0": (400, 600, 30),
         "LunarLander-v2": (400, 600, 50), "LunarLanderContinuous-v2": (400, 600, 50),
         "InvertedDoublePendulum-v4": (480, 480, 20), "Hopper-v4": (480, 480, 125),
         "HalfCheetah-v4": (480, 480, 20)}


@pytest.mark.parametrize("env_id", gairl.env_ids())
def test_rgb_array_frames_follow_the_state_and_repeat(env_id):
    h, w, fps = FRAME[env_id]
    frames = []
    for _ in range(2):
        env = gairl.make(env_id, render_mode="rgb_array")
        assert env.render_mode == "rgb_array"
        assert env.metadata["render_modes"] == ["rgb_array"] and env.metadata["render_fps"] == fps
        env.reset(seed=3)
        env.action_space.seed(3)
        first = env.render()
        for _ in range(15):
            if any(env.step(env.action_space.sample())[2:4]):
                break
        frames.append((first, env.render()))
    (a0, a1), (b0, b1) = frames
    assert a0.shape == (h, w, 3) and a0.dtype == np.uint8 and a0.flags.c_contiguous
    assert np.array_equal(a0, b0) and np.array_equal(a1, b1)  # the same state, the same bytes
    assert not np.array_equal(a0, a1)                         # the picture moves with the state
    assert len(np.unique(a0.reshape(-1, 3), axis=0)) >= 3     # background and shapes drawn


def test_cartpole_cart_is_drawn_where_the_state_puts_it():
    env = gairl.make("CartPole-v1", render_mode="rgb_array")
    obs, _ = env.reset(seed=0)
    done, frames = False, 0
    while not done:  # pushed right until the pole falls
        frame = env.render()
        # 125 px per metre, x = 0 at column 300; the cart (black) spans rows 285-315, and row
        # 310 holds nothing else of the same colour.
        cols = np.flatnonzero((frame[310] == 0).all(axis=1))
        assert 49 <= len(cols) <= 51
        assert abs(cols.mean() + 0.5 - (300 + 125 * obs[0])) <= 1.0
        assert (frame[350, 0] == 255).all()  # the white background below the track
        obs, _, term, trunc, _ = env.step(1)
        done, frames = term or trunc, frames + 1
    assert frames >= 5 and obs[0] > 0.02  # the cart did move right


def test_render_size_and_modes():
    env = gairl.make("CartPole-v1", render_mode="rgb_array", width=150, height=120)
    env.reset(seed=1)
    frame = env.render()
    assert frame.shape == (120, 150, 3)
    # 4.8 x 3.2 m fitted into 150 x 120 keeps its aspect: 100 rows drawn, 10 of margin above
    # and below in the page's grey.
    assert (frame[0, 0] == [0xE9, 0xEC, 0xF0]).all() and (frame[60, 0] == 255).all()
    plain = gairl.make("CartPole-v1")
    plain.reset(seed=1)
    assert plain.render() is None and plain.render_mode is None
    with pytest.raises(gairl.ConfigError, match="render size"):
        gairl.make("CartPole-v1", render_mode="rgb_array", width=0).render()
