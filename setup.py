"""Packages the Python module that the CMake build makes (docs/python.md, "pip").

    pip install --no-build-isolation .      # offline: setuptools and wheel from Debian

Runs the normal build (scripts/build.sh's configuration) for the module's target into build/
(or $PATINA_BUILD_DIR) for this interpreter, then copies build/python/patina into the wheel.
"""
import os
import pathlib
import shutil
import subprocess
import sys
import sysconfig

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

ROOT = pathlib.Path(__file__).resolve().parent
BUILD = pathlib.Path(os.environ.get("PATINA_BUILD_DIR", ROOT / "build"))


class CMakeBuild(build_py):
    def run(self):
        build = BUILD
        if not (build / "build.ninja").exists():
            subprocess.check_call(["cmake", "-S", str(ROOT), "-B", str(build), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
                                   "-DPython3_EXECUTABLE=" + sys.executable])
        subprocess.check_call(["cmake", "--build", str(build), "--target", "patina_python"])
        package = build / "python" / "patina"
        suffix = sysconfig.get_config_var("EXT_SUFFIX")
        if not (package / ("_patina" + suffix)).exists():
            sys.exit("%s holds no _patina%s: that build folder was configured for another Python; "
                     "set PATINA_BUILD_DIR to a new folder" % (package, suffix))
        target = pathlib.Path(self.build_lib) / "patina"
        shutil.rmtree(target, ignore_errors=True)
        shutil.copytree(package, target)


class BinaryDistribution(Distribution):
    def has_ext_modules(self):
        return True  # a platform wheel: it holds the compiled module


BUILD.mkdir(parents=True, exist_ok=True)
setup(packages=["patina"], package_dir={"patina": "python/patina"}, cmdclass={"build_py": CMakeBuild},
      distclass=BinaryDistribution,
      # setuptools' own folders inside the build folder, not in the sources
      options={"egg_info": {"egg_base": str(BUILD)}, "build": {"build_base": str(BUILD / "setuptools")}})
