"""gairl.sweep and gairl.report: the one-call `gairl sweep` / `gairl report` (python/gairl/
experiment.py): a tiny two-seed grid run by Python workers gives `gairl run`'s numbers, a second
call skips the finished runs, the report aggregates both seeds, and Ctrl-C stops the sweep with
its running run killed and resumable."""

import json
import os
import signal

import pytest

import gairl
from gairl.data import _toml_value
from test_data import TINY


def _sweep_file(tmp_path, seeds):
    (tmp_path / "base.toml").write_text('env = "CartPole-v1"\n')
    sets = ", ".join(json.dumps(f"{k}={_toml_value(v)}") for k, v in TINY.items())
    text = (f'name = "pytiny"\nout = {json.dumps(str(tmp_path / "sweep"))}\nfigure = "curves"\n'
            f"seeds = {list(seeds)}\nalphas = [1.0]\nset = [{sets}]\n\n[[tasks]]\n"
            'label = "CO"\nconfig = "base.toml"\nqualities = ["optimal"]\n')
    path = tmp_path / "pytiny.toml"
    path.write_text(text)
    return path


def _numbers(summary):
    return {name: {k: a[k] for k in ("env_steps", "eval", "test_runs")}
            for name, a in summary["agents"].items()}


def test_sweep_runs_skips_and_reports(tmp_path, cli):
    config = _sweep_file(tmp_path, [0, 1])
    seen, lines = [], []
    result = gairl.sweep(config, jobs=2, threads_per_run=1, cores=2,
                         progress=lambda ended, total: seen.append((ended, total)),
                         log=lines.append)
    assert (result["done"], result["skipped"], result["failed"]) == (2, 0, 0)
    assert seen[-1] == (2, 2) and any("sweep: finished" in line for line in lines)
    runs = result["runs"]
    assert [r["outcome"] for r in runs] == ["done", "done"]
    # The Python worker's run is `gairl run`'s: the same arguments give the same numbers.
    args = json.loads((tmp_path / "sweep" / runs[0]["name"] / "run.json").read_text())["args"]
    out = args.index("--out")
    args[out + 1] = str(tmp_path / "cli-run")
    cli(*args)
    sweep_summary = json.loads((tmp_path / "sweep" / runs[0]["name"] / "summary.json").read_text())
    cli_summary = json.loads((tmp_path / "cli-run" / "summary.json").read_text())
    assert _numbers(sweep_summary) == _numbers(cli_summary)
    assert sweep_summary["feedback"] == cli_summary["feedback"]

    again = gairl.sweep(config, jobs=2, threads_per_run=1, cores=2, log=lambda line: None)
    assert (again["done"], again["skipped"]) == (0, 2)

    rep = gairl.report(result["sweep_dir"], out=tmp_path / "report")
    assert os.path.exists(rep["html"]) and rep["runs_read"] == 2 and rep["svg"]
    groups = rep["report"]["groups"]
    assert [(g["label"], g["seeds"]) for g in groups] == [("CO", [0, 1])]


def test_sweep_refuses_bad_arguments(tmp_path):
    config = _sweep_file(tmp_path, [0])
    with pytest.raises(gairl.ConfigError, match="--threads-per-run"):
        gairl.sweep(config, jobs=2, threads_per_run=4, cores=2, log=lambda line: None)
    with pytest.raises(gairl.ConfigError, match="nosuch"):
        gairl.sweep(config, tasks=["nosuch"], log=lambda line: None)
    with pytest.raises(gairl.IoError):
        gairl.report(tmp_path / "missing")
    assert not (tmp_path / "sweep").exists()


def test_ctrl_c_stops_the_sweep_and_the_next_call_resumes(tmp_path):
    config = _sweep_file(tmp_path, [0, 1])
    started = []

    def log(line):
        if line.startswith("sweep: started"):
            started.append(line)
            if len(started) == 2:  # the second run is training: Ctrl-C
                os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt) as e:
        gairl.sweep(config, jobs=1, threads_per_run=1, cores=1, log=log)
    sweep_dir = e.value.sweep_dir
    names = sorted(p.name for p in (tmp_path / "sweep").iterdir() if p.is_dir())
    assert sweep_dir == str(tmp_path / "sweep") and len(names) == 2
    assert (tmp_path / "sweep" / names[0] / "summary.json").exists()
    second = tmp_path / "sweep" / names[1]
    assert (second / "run.json").exists() and not (second / "summary.json").exists()

    result = gairl.sweep(config, jobs=1, threads_per_run=1, cores=1, log=lambda line: None)
    assert (result["done"], result["skipped"], result["failed"]) == (1, 1, 0)
    assert [r["outcome"] for r in result["runs"]] == ["skipped", "done"]
    assert result["runs"][1]["resumed"]
