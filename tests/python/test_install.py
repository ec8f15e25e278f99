"""The offline install (pyproject.toml + setup.py): pip with Debian's setuptools and no package
index puts a working gairl into a venv, reusing the build tree the tests run from."""

import os
import pathlib
import subprocess
import sys

import pytest

import gairl

REPO = pathlib.Path(__file__).resolve().parents[2]


def test_pip_install_offline_into_a_venv(tmp_path):
    pytest.importorskip("ensurepip")  # Debian: python3-venv
    pytest.importorskip("setuptools")
    build_dir = pathlib.Path(gairl.__file__).resolve().parents[2]  # BUILD/python/gairl/..
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)],
                   check=True, timeout=300)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(GAIRL_BUILD_DIR=str(build_dir), GAIRL_BUILD_JOBS="2", PIP_NO_CACHE_DIR="1")
    done = subprocess.run([str(venv / "bin" / "pip"), "install", "--no-build-isolation",
                           "--no-index", str(REPO)], env=env, capture_output=True, text=True,
                          timeout=900, check=False)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    probe = ("import gairl, sys; e = gairl.make('CartPole-v1'); "
             "print(gairl.__file__); print(e.reset(seed=0)[0].tolist())")
    out = subprocess.run([str(venv / "bin" / "python"), "-c", probe], env=env, cwd=tmp_path,
                         capture_output=True, text=True, timeout=120, check=True).stdout.split("\n")
    assert out[0].startswith(str(venv)) and "site-packages" in out[0]
    assert out[1] == str(gairl.make("CartPole-v1").reset(seed=0)[0].tolist())
