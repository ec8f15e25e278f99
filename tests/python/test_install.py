"""The offline install (pyproject.toml + setup.py): pip with Debian's setuptools and no package
index puts a working gairl into a venv, reusing the build tree the tests run from, and the
installed package serves the live page from the files it carries (gairl/share/web), not from
the source tree. One install (module fixture) for both tests; the venv is made without its own
pip (Debian's, from the system site-packages, installs into it), which saves ensurepip's time."""

import importlib.util
import os
import pathlib
import subprocess
import sys

import pytest

import gairl

REPO = pathlib.Path(__file__).resolve().parents[2]


def _need(module, package):
    # Looked up, not imported: importing pip here would spoil setuptools' distutils for pip's run.
    if importlib.util.find_spec(module) is None:
        pytest.skip(f"the offline install needs {module} (Debian: {package}), not importable")


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv folder, environment without PYTHONPATH) with gairl pip-installed into the venv."""
    _need("venv", "python3-venv")
    _need("pip", "python3-pip")
    _need("setuptools", "python3-setuptools")
    tmp = tmp_path_factory.mktemp("install")
    build_dir = pathlib.Path(gairl.__file__).resolve().parents[2]  # BUILD/python/gairl/..
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", "--system-site-packages",
                    str(venv)], check=True, timeout=120)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(GAIRL_BUILD_DIR=str(build_dir), GAIRL_BUILD_JOBS="2", PIP_NO_CACHE_DIR="1")
    env.pop("GAIRL_DATA_DIR", None)
    done = subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install",
                           "--no-build-isolation", "--no-index", "--no-deps", str(REPO)],
                          env=env, capture_output=True, text=True, timeout=900, check=False)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    return venv, env


def _run_in(venv, env, cwd, code):
    return subprocess.run([str(venv / "bin" / "python"), "-c", code], env=env, cwd=cwd,
                          capture_output=True, text=True, timeout=120, check=True).stdout.split("\n")


def test_pip_install_offline_into_a_venv(installed, tmp_path):
    venv, env = installed
    probe = ("import gairl, sys; e = gairl.make('CartPole-v1'); "
             "print(gairl.__file__); print(e.reset(seed=0)[0].tolist())")
    out = _run_in(venv, env, tmp_path, probe)
    assert out[0].startswith(str(venv)) and "site-packages" in out[0]
    assert out[1] == str(gairl.make("CartPole-v1").reset(seed=0)[0].tolist())


def test_the_installed_package_serves_its_own_page(installed, tmp_path):
    venv, env = installed
    site = next(venv.glob("lib/python*/site-packages/gairl"))
    page = site / "share" / "web" / "index.html"
    assert page.is_file() and (site / "share" / "mujoco" / "hopper.xml").is_file()
    assert page.read_bytes() == (REPO / "web" / "index.html").read_bytes()
    # Marked, so that GET / shows which copy was served.
    page.write_text(page.read_text() + "\n<!-- the installed copy -->\n")
    probe = ("import gairl, urllib.request\n"
             "print(gairl._gairl.find_data('web/index.html'))\n"
             "with gairl.serve(watch='CartPole-v1', port=0, fps=100) as s:\n"
             "    body = urllib.request.urlopen(s.url, timeout=60).read().decode()\n"
             "print('installed copy' in body, '<html' in body.lower())\n"
             "try:\n"
             "    gairl._gairl.find_data('web/nothing.html')\n"
             "except gairl.IoError as e:\n"
             "    print(repr(str(e)))\n")
    out = _run_in(venv, env, tmp_path, probe)
    assert out[0] == str(page)
    assert out[1] == "True True"
    assert str(site / "share" / "web" / "nothing.html") in out[2]  # the error names the places


def test_a_missing_data_file_names_every_place_searched():
    with pytest.raises(gairl.IoError, match="web/nothing.html") as e:
        gairl._gairl.find_data("web/nothing.html")
    share = pathlib.Path(gairl.__file__).resolve().parent / "share"
    assert str(share / "web" / "nothing.html") in str(e.value)
    assert str(REPO / "web" / "nothing.html") in str(e.value)
