"""The build step of `pip install --no-build-isolation --no-index .` (pyproject.toml): the
extension gairl._gairl is the CMake target _gairl, built in GAIRL_BUILD_DIR (default
build/pip; an existing build tree such as build/Release is reused as it is) for the Python
that runs pip, and copied into the wheel beside python/gairl/*.py. The data files the package
needs at run time go into the wheel's gairl/share/ (laid out as CMake's share/gairl/): the live
page (web/) and the MuJoCo models; gairl/__init__.py points the C++ data lookup there."""

import os
import pathlib
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

ROOT = pathlib.Path(__file__).resolve().parent


# (folder in the wheel's gairl/share/, folder in the source tree, file patterns): what
# src/gairl/core/paths.cc's find_data looks up as "web/…" and "mujoco/…".
PACKAGE_DATA = [("web", "web", ("*.html", "*.js", "*.css")),
                ("mujoco", "src/gairl/envs/mujoco/assets", ("*.xml",))]


class BuildPyWithData(build_py):
    def run(self):
        super().run()
        for kind, source, patterns in PACKAGE_DATA:
            files = sorted(f for pattern in patterns for f in (ROOT / source).glob(pattern))
            if not files:
                raise RuntimeError(f"{ROOT / source}: none of {patterns} found (the package data)")
            dest = pathlib.Path(self.build_lib) / "gairl" / "share" / kind
            dest.mkdir(parents=True, exist_ok=True)
            for f in files:
                shutil.copy2(f, dest / f.name)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = _BUILD
        if not (build / "CMakeCache.txt").exists():
            subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                            "-DGAIRL_TESTS=OFF", "-DGAIRL_BENCH=OFF", "-DGAIRL_APPS=OFF",
                            f"-DPython3_EXECUTABLE={sys.executable}"], check=True)
        jobs = os.environ.get("GAIRL_BUILD_JOBS", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build), "--target", "_gairl", "-j", jobs],
                       check=True)
        built = sorted((build / "python" / "gairl").glob("_gairl*.so"))
        if not built:
            raise RuntimeError(f"{build}/python/gairl: no _gairl module was built (is pybind11 "
                               "found? see the CMake output above)")
        dest = pathlib.Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built[0], dest)


# setuptools' own build files go under the build tree, not into the source tree.
_BUILD = pathlib.Path(os.environ.get("GAIRL_BUILD_DIR", ROOT / "build" / "pip")).resolve()
(_BUILD / "setuptools").mkdir(parents=True, exist_ok=True)
setup(ext_modules=[Extension("gairl._gairl", sources=[])],
      cmdclass={"build_ext": CMakeBuild, "build_py": BuildPyWithData},
      options={"build": {"build_base": str(_BUILD / "setuptools")},
               "egg_info": {"egg_base": str(_BUILD / "setuptools")}})
