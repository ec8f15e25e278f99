"""gairl.train / gairl.eval: `gairl train` and `gairl eval` as calls, their progress callback, and
an interrupt (an exception of the callback, or SIGINT) that leaves a resumable folder."""

import json
import os
import pathlib
import signal
import subprocess
import sys
import textwrap

import pytest

import gairl

REPO = pathlib.Path(__file__).resolve().parents[2]
TINY = {"loop.learning_starts": 300, "loop.train_freq": 50, "loop.gradient_steps": 2,
        "loop.eval_freq": 600, "loop.eval_episodes": 2, "dqn.buffer_size": 2000,
        "dqn.net.hidden": [16, 16]}
CONFIG = REPO / "configs" / "dqn" / "CartPole-v1.toml"


def tiny_dqn(out, **kw):
    return gairl.train("dqn", "CartPole-v1", 1200, config=CONFIG, overrides=TINY, out=out,
                       checkpoint_every=300, **kw)


def test_train_reports_progress_and_eval_evaluates_the_policy(tmp_path):
    seen = []
    summary = tiny_dqn(tmp_path / "run", progress=lambda done, total: seen.append((done, total)))
    assert summary["run_dir"] == str(tmp_path / "run")
    assert summary["algo"] == "dqn" and summary["env_steps"] == 1200
    assert seen and seen[-1] == (1200, 1200) and all(t == 1200 for _, t in seen)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)
    with open(tmp_path / "run" / "summary.json", encoding="utf-8") as f:
        assert json.load(f)["eval"] == summary["eval"]

    policy = tmp_path / "run" / "policy"
    got = gairl.eval(policy, episodes=3, seed=7)
    assert got["episodes"] == 3 and len(got["returns"]) == 3
    # The returns of the policy's own episodes, stepped from Python with the same seeds.
    pol, env = gairl.Policy.load(policy), gairl.make("CartPole-v1")
    for i, (ret, length) in enumerate(zip(got["returns"], got["lengths"])):
        obs, _ = env.reset(seed=7 + i)
        total, steps, done = 0.0, 0, False
        while not done:
            obs, r, term, trunc, _ = env.step(pol.act(obs))
            total, steps, done = total + r, steps + 1, term or trunc
        assert (total, steps) == (ret, length)
    assert gairl.eval(pol, gairl.make("CartPole-v1"), 3, 7) == got
    with pytest.raises(gairl.ConfigError, match="do not match"):
        gairl.eval(policy, "MountainCar-v0")


def test_eval_equals_the_command_line(cli):
    policy = REPO / "data" / "demonstrators" / "CartPole-v1" / "optimal"
    got = gairl.eval(policy, episodes=2, seed=3)
    want = json.loads(cli("eval", policy, "--episodes", 2, "--seed", 3, "--returns"))
    assert got["returns"] == want["returns"] and got["lengths"] == want["lengths"]
    assert got["mean"] == want["mean"] and got["std"] == want["std"]


def test_an_exception_in_the_callback_stops_at_a_checkpoint_and_resume_finishes(tmp_path):
    whole = tiny_dqn(tmp_path / "whole")

    def stop(done, total):
        if done >= 400:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt) as caught:
        tiny_dqn(tmp_path / "cut", progress=stop)
    cut = tmp_path / "cut"
    assert caught.value.run_dir == str(cut)
    assert (cut / "checkpoint.safetensors").exists() and not (cut / "summary.json").exists()
    resumed = gairl.train(resume=cut)
    assert resumed["env_steps"] == 1200 and resumed["run_dir"] == str(cut)
    assert resumed["eval"] == whole["eval"]  # resuming gives the uninterrupted run's numbers


def test_sigint_stops_a_training_subprocess_at_a_checkpoint(tmp_path):
    out = tmp_path / "sig"
    script = textwrap.dedent(f"""
        import sys, gairl
        started = []
        def progress(done, total):
            if not started:
                started.append(done)
                print("started", flush=True)
        try:
            gairl.train("dqn", "CartPole-v1", 2_000_000, config={str(CONFIG)!r},
                        overrides={TINY!r}, out={str(out)!r}, checkpoint_every=300,
                        progress=progress)
        except KeyboardInterrupt as e:
            print("interrupted", e.run_dir, flush=True)
            sys.exit(3)
        """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True,
                            env=dict(os.environ))
    try:
        assert proc.stdout.readline().strip() == "started"
        proc.send_signal(signal.SIGINT)
        rest, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 3 and rest.split() == ["interrupted", str(out)]
    assert (out / "checkpoint.safetensors").exists() and not (out / "summary.json").exists()
