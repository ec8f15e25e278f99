"""Shared fixtures of the Python tests (run by CTest as `python3 -m pytest tests/python` with
PYTHONPATH=BUILD/python and GAIRL_CLI=BUILD/apps/gairl; docs/python.md)."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
REFERENCE = REPO / "tests" / "data" / "reference"


def reference_file(env_id):
    for sub in ("gymnasium", "mujoco"):
        path = REFERENCE / sub / f"{env_id}.json"
        if path.exists():
            return path
    raise FileNotFoundError(f"no reference rollouts for {env_id} under {REFERENCE}")


def load_reference(env_id):
    with open(reference_file(env_id), encoding="utf-8") as f:
        return json.load(f)


@pytest.fixture(scope="session")
def cli():
    """Runs the gairl command line (the C++ side of the parity tests)."""
    exe = os.environ.get("GAIRL_CLI")
    if not exe:
        pytest.skip("GAIRL_CLI not set (the command line is not built: GAIRL_APPS=OFF)")

    def run(*args):
        done = subprocess.run([exe, *map(str, args)], cwd=REPO, capture_output=True, text=True,
                              timeout=600, check=False)
        assert done.returncode == 0, f"gairl {' '.join(map(str, args))}: {done.stderr}"
        return done.stdout

    return run
