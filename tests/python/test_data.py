"""Policies, datasets and the feedback log through NumPy; gairl.run equals `gairl run`."""

import json

import numpy as np
import pytest

import gairl
from conftest import REPO

DEMONSTRATORS = REPO / "data" / "demonstrators"


def test_policy_single_and_batched_agree():
    dqn = gairl.Policy.load(DEMONSTRATORS / "CartPole-v1" / "optimal")
    assert dqn.kind == "q_greedy" and dqn.env_id == "CartPole-v1"
    rng = np.random.default_rng(0)
    obs = rng.normal(scale=0.1, size=(16, 4)).astype(np.float32)
    batch = dqn.act(obs)
    assert batch.dtype == np.int64 and batch.shape == (16,)
    assert [dqn.act(o) for o in obs] == batch.tolist()
    q = dqn.q_values(obs)
    assert q.shape == (16, 2) and q.dtype == np.float32
    assert np.array_equal(q.argmax(axis=1), batch)
    assert np.array_equal(dqn.q_values(obs[3]), q[3])
    with pytest.raises(gairl.InvalidState, match="mean_action.*gaussian.*q_greedy"):
        dqn.mean_action(obs)
    with pytest.raises(gairl.ShapeError, match=r"\(4,\) or \(N, 4\)"):
        dqn.act(np.zeros(5, dtype=np.float32))

    td3 = gairl.Policy.load(DEMONSTRATORS / "Hopper-v4" / "optimal")
    obs = rng.normal(scale=0.1, size=(8, 11)).astype(np.float32)
    acts = td3.act(obs)
    assert acts.shape == (8, 3) and acts.dtype == np.float32
    assert np.array_equal(np.stack([td3.act(o) for o in obs]), acts)
    assert td3.action_space.contains(acts[0])


def test_policy_save_load_round_trip(tmp_path):
    p = gairl.Policy.load(DEMONSTRATORS / "LunarLander-v2" / "optimal")
    p.save(tmp_path / "copy")
    q = gairl.Policy.load(tmp_path / "copy")
    obs = np.random.default_rng(1).normal(size=(32, 8)).astype(np.float32)
    assert np.array_equal(p.q_values(obs), q.q_values(obs)) and q.algo == p.algo
    with pytest.raises(gairl.IoError, match="nowhere"):
        gairl.Policy.load(tmp_path / "nowhere")


def test_dataset_arrays_and_round_trip(tmp_path):
    d = gairl.Dataset.load(REPO / "data" / "demos" / "CartPole-v1" / "optimal")
    assert d.env_id == "CartPole-v1" and len(d) == d.metadata["total_episodes"] > 0
    assert d.total_steps == d.metadata["total_steps"]
    e = d[0]
    T = e.total_steps
    assert e.observations.shape == (T + 1, 4) and e.observations.dtype == np.float32
    assert e.actions.shape == (T,) and e.actions.dtype == np.int64
    assert e.rewards.dtype == np.float64 and e.terminations.dtype == np.bool_
    assert e.truncations.dtype == np.bool_ and e.terminations.shape == (T,)
    back = gairl.Dataset.write(tmp_path / "copy", "CartPole-v1", d.episodes[:3],
                               dataset_id="test/CartPole-v1/copy-v0", author="pytest")
    assert back.metadata["dataset_id"] == "test/CartPole-v1/copy-v0" and len(back) == 3
    for a, b in zip(d.episodes[:3], back):
        for field in ("observations", "actions", "rewards", "terminations", "truncations"):
            assert np.array_equal(getattr(a, field), getattr(b, field)), field
            assert getattr(a, field).dtype == getattr(b, field).dtype, field
    hop = gairl.Dataset.load(REPO / "data" / "demos" / "Hopper-v4" / "optimal")
    assert hop[0].actions.shape == (hop[0].total_steps, 3) and hop[0].actions.dtype == np.float32
    bad = dict(observations=e.observations[:, :3], actions=e.actions, rewards=e.rewards,
               terminations=e.terminations, truncations=e.truncations)
    with pytest.raises(gairl.ShapeError, match=r"episodes\[0\].observations.*\(T, 4\)"):
        gairl.Dataset.write(tmp_path / "bad", "CartPole-v1", [bad])
    assert not (tmp_path / "bad").exists()
    with pytest.raises(gairl.IoError, match="missing-dataset"):
        gairl.Dataset.load(tmp_path / "missing-dataset")


def test_feedback_log_as_dicts(tmp_path):
    path = tmp_path / "feedback.jsonl"
    header = {"format": "gairl-feedback-log", "version": 1, "run": "r1", "env": "CartPole-v1",
              "scale": 2, "created": "2026-12-18T00:00:00Z", "meta": {"seed": 3}}
    event = {"run": "r1", "episode": 0, "step": 4, "value": -1.0, "source": "person",
             "time_given": 1.5, "time_received": 1.6, "weight": 1.0, "press": 0,
             "received_episode": 0, "received_step": 5}
    path.write_text(json.dumps(header) + "\n" + json.dumps(event) + "\n"
                    + json.dumps(dict(event, step=5, value=2.0, press=1)) + "\n{\"run\"")
    log = gairl.load_feedback_log(path)
    assert isinstance(log, list) and len(log) == 2
    assert log[0] == event and log[1]["value"] == 2.0
    assert log.header["env"] == "CartPole-v1" and log.header["meta"] == {"seed": 3}
    assert log.torn_tail and "feedback.jsonl" in log.warning
    path.write_text(json.dumps(header) + "\n" + json.dumps(dict(event, value=3.0)) + "\n\n")
    with pytest.raises(gairl.IoError, match="feedback.jsonl"):
        gairl.load_feedback_log(path)


TINY = {"gail.total_steps": 2048, "gail.g_steps": 1, "gail.trpo.timesteps_per_batch": 512,
        "part2.total_steps": 1500, "part2.learning_starts": 500, "dqn.buffer_size": 5000,
        "dqn.net.hidden": [32, 32], "bc.max_epochs": 5, "eval.final_episodes": 3,
        "eval.test_runs": 2, "eval.curve_freq": 1000, "eval.curve_episodes": 1,
        "feedback.train_every": 100, "hrn.updates_per_feedback": 5}  # tests/pipeline/tiny_run.h


def assert_golden(summary):
    """The tiny run's pinned numbers (tests/data/golden/tiny-run.json): agents and feedback."""
    with open(REPO / "tests" / "data" / "golden" / "tiny-run.json", encoding="utf-8") as f:
        golden = json.load(f)
    for name, want in golden["agents"].items():
        for key in ("env_steps", "eval", "test_runs"):
            assert summary["agents"][name][key] == want[key], f"{name}.{key}"
    assert summary["feedback"] == golden["feedback"]


def test_run_gives_the_golden_numbers(tmp_path):
    summary = gairl.run(overrides=TINY, out=tmp_path / "run")
    assert_golden(summary)
    log = gairl.load_feedback_log(tmp_path / "run" / "feedback.jsonl")
    assert len(log) == summary["feedback"]["events"] and not log.torn_tail
    assert gairl.Policy.load(tmp_path / "run" / "policies" / "gairl").env_id == "CartPole-v1"
    with pytest.raises(gairl.ConfigError, match="feedback"):
        gairl.run(overrides=TINY, out=tmp_path / "run")  # a folder holding a run is refused
    with pytest.raises(gairl.ConfigError, match="nosuchkey"):
        gairl.run(overrides={"nosuchkey": 1}, out=tmp_path / "other")
    assert not (tmp_path / "other").exists()
