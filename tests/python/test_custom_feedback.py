"""Your own feedback: a Python gairl.FeedbackSource in gairl.run, and the issue's end-to-end
test: GAIRL trained through gairl.run on a Python corridor, from demonstrations recorded on it
and a scripted Python teacher, reaches the goal (docs/python.md, "Your own feedback")."""

import pytest

import gairl
from corridor import Corridor, CorridorTeacher, walk_right

# A budget of seconds: Part 1 of 1024 steps, then 1000 steps per Part 2 agent.
CORRIDOR_RUN = {
    "gail.total_steps": 1024, "gail.g_steps": 1, "gail.trpo.timesteps_per_batch": 256,
    "part2.total_steps": 1000, "part2.learning_starts": 200, "dqn.buffer_size": 2000,
    "dqn.net.hidden": [32, 32], "dqn.exploration_fraction": 0.3, "bc.max_epochs": 5,
    "eval.final_episodes": 5, "eval.test_runs": 2, "eval.curve_freq": 500,
    "eval.curve_episodes": 1, "feedback.train_every": 50, "hrn.updates_per_feedback": 5,
}
CORRIDOR = gairl.CustomEnv(Corridor, id="Corridor-v0", feedback_scale=2)


@pytest.fixture(scope="module")
def corridor_demos(tmp_path_factory):
    out = tmp_path_factory.mktemp("corridor") / "demos"
    gairl.demos.record(CORRIDOR, walk_right, 10, out, seed=100)
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_gairl_trained_on_a_python_corridor_reaches_the_goal(corridor_demos, tmp_path, seed):
    teacher = CorridorTeacher()
    summary = gairl.run(env=CORRIDOR, demos=corridor_demos, feedback=teacher,
                        overrides=dict(CORRIDOR_RUN, seed=seed), out=tmp_path / "run")
    gairl_agent = summary["agents"]["gairl"]
    # Reward 1 only at the goal: a mean return of 1 is every final episode reaching it.
    assert gairl_agent["eval"]["mean"] == 1.0, gairl_agent
    assert gairl_agent["test_runs"]["returns"] == [1.0, 1.0]
    assert teacher.part2 and teacher.shown > 0
    log = gairl.load_feedback_log(summary["run_dir"] + "/feedback.jsonl")
    assert log.header["env"] == "Corridor-v0"
    assert summary["feedback"]["source"] == "external"
    assert len(log) == summary["feedback"]["events"] == summary["feedback"]["labels"] > 0
    assert {e["value"] for e in log} <= {2.0, 1.0, -1.0}
    assert all(e["source"] == "simulated" and e["weight"] == 1.0 for e in log)


class _Bad(gairl.FeedbackSource):
    def __init__(self, press):
        self.press = press

    def feedback(self, obs, action, episode, step, info):
        return self.press


@pytest.mark.parametrize("press,pattern", [
    (3, r"_Bad.feedback\(\) value.*3"),
    ("good", r"_Bad.feedback\(\): expected None, a value"),
    ({"value": 1, "episode": 0, "step": 10**6}, r"names episode 0 step 1000000, not a step shown"),
    ({"value": 1, "weight": 2.0}, r"weight must be in \(0, 1\]"),
    ({"step": 0}, r"a press dict needs 'value'"),
])
def test_bad_presses_stop_the_run_with_a_clear_error(corridor_demos, tmp_path, press, pattern):
    with pytest.raises(gairl.ConfigError, match=pattern):
        gairl.run(env=CORRIDOR, demos=corridor_demos, feedback=_Bad(press),
                  overrides=CORRIDOR_RUN, out=tmp_path / "run")


def test_the_feedback_source_replaces_the_simulated_trainer_on_built_in_tasks(tmp_path):
    class Counter(gairl.FeedbackSource):
        origin = "person"

        def __init__(self):
            self.calls = []

        def feedback(self, obs, action, episode, step, info):
            self.calls.append((episode, step))
            if step == 3:
                return [{"value": -1, "step": 1}, 1]  # an earlier step, then this one
            return None

    source = Counter()
    summary = gairl.run(overrides={"demos": "builtin", "gail.total_steps": 512,
                                   "gail.trpo.timesteps_per_batch": 256, "part2.total_steps": 300,
                                   "part2.learning_starts": 100, "eval.final_episodes": 1,
                                   "eval.test_runs": 1, "bc.max_epochs": 1},
                        feedback=source, out=tmp_path / "run")
    log = gairl.load_feedback_log(summary["run_dir"] + "/feedback.jsonl")
    episodes_with_step_3 = {e for e, s in source.calls if s == 3}
    assert len(log) == 2 * len(episodes_with_step_3) > 0
    assert [(e["step"], e["value"]) for e in log[:2]] == [(1, -1.0), (3, 1.0)]
    assert all(e["source"] == "person" for e in log)
    assert log[0]["press"] + 1 == log[1]["press"]


def test_external_source_without_a_source_is_refused(tmp_path):
    with pytest.raises(gairl.ConfigError, match='feedback.source = "external"'):
        gairl.run(overrides={"feedback.source": "external", "demos": "builtin"},
                  out=tmp_path / "run")
