"""gairl.run's progress callback, its Ctrl-C (a KeyboardInterrupt in the callback, or SIGINT)
leaving a resumable folder, and run(..., resume=True) ending with an unbroken run's numbers (the
golden file of the tiny run, tests/data/golden/tiny-run.json)."""

import signal

import pytest

import gairl
from test_data import TINY, assert_golden


def stop_in(stage, how):
    """A progress callback recording its calls that interrupts at `stage`'s first step line."""
    calls = []

    def progress(name, steps, line):
        calls.append((name, steps, line))
        if name == stage and steps is not None:
            how()

    return progress, calls


def keyboard_interrupt():
    raise KeyboardInterrupt


@pytest.mark.parametrize("stage,how,jobs", [
    ("gairl", keyboard_interrupt, 1),
    ("dqnd", lambda: signal.raise_signal(signal.SIGINT), 1),
    ("dqnh", keyboard_interrupt, 2)])  # the callback on an agent thread; the others stop too
def test_interrupted_run_resumes_to_the_unbroken_numbers(tmp_path, stage, how, jobs):
    out = tmp_path / "run"
    progress, calls = stop_in(stage, how)
    with pytest.raises(KeyboardInterrupt) as e:
        gairl.run(overrides=TINY, out=out, progress=progress, jobs=jobs)
    assert e.value.run_dir == str(out)
    assert not (out / "summary.json").exists()
    assert calls[-1][0] == stage and calls[-1][1] is not None
    # Step counts of each agent increase; the stages before the interrupted one finished.
    seen = {}
    for name, steps, _ in calls:
        if steps is not None:
            assert steps > seen.get(name, 0), (name, steps)
            seen[name] = steps
    assert (out / "stages" / "part1.json").exists()
    assert jobs > 1 or (out / "stages" / "bc.json").exists()
    assert not (out / "stages" / f"{stage}.json").exists()
    with pytest.raises(gairl.ConfigError, match="alpha"):
        gairl.run(overrides={**TINY, "alpha": 0.123}, out=out, resume=True)
    resumed_calls = []
    summary = gairl.run(overrides=TINY, out=out, resume=True, jobs=jobs,
                        progress=lambda *a: resumed_calls.append(a))
    assert_golden(summary)
    assert any("resuming" in line for _, _, line in resumed_calls)
    log = gairl.load_feedback_log(out / "feedback.jsonl")
    assert len(log) == summary["feedback"]["events"] and not log.torn_tail


def test_progress_names_every_agent_with_increasing_steps(tmp_path):
    calls = []
    summary = gairl.run(overrides=TINY, out=tmp_path / "run",
                        progress=lambda *a: calls.append(a))
    assert_golden(summary)  # a callback changes no number
    stepped = {name for name, steps, _ in calls if steps is not None}
    assert stepped == {"part1", "gairl", "dqnd", "dqnh", "gail"}
    assert {name for name, _, _ in calls} >= {"gairl run", "part 1", "bc", "gairl", "dqnd",
                                             "dqnh", "gail"}
    part1 = [steps for name, steps, _ in calls if name == "part1"]
    assert part1 == [1024, 2048]  # every curve_freq steps of Part 1's 2048 (TRPO batches of 512)
    assert [steps for name, steps, _ in calls if name == "dqnd"] == [1024, None]
