"""`pip install --no-build-isolation .` works offline: setup.py packages the CMake build's module."""
import os
import subprocess
import sys
import zipfile

from conftest import BUILD, ROOT


def test_an_offline_wheel_holds_the_built_module(workdir):
    env = dict(os.environ, PATINA_BUILD_DIR=str(BUILD), PIP_NO_INDEX="1")
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-build-isolation", "--no-deps", "--no-index",
                           "-w", str(workdir), str(ROOT)], capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    wheels = list(workdir.glob("patina-*.whl"))
    assert len(wheels) == 1
    names = zipfile.ZipFile(wheels[0]).namelist()
    assert "patina/__init__.py" in names and "patina/nodes.py" in names
    assert any(n.startswith("patina/_patina") and n.endswith(".so") for n in names), names
    assert "patina/libpatina_image_oiio.so" in names
    assert not (ROOT / "patina.egg-info").exists(), "setuptools wrote into the source tree"
