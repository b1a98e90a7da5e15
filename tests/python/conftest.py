"""Shared fixtures of the Python module's tests (run by ctest as python/pytest, see CMakeLists.txt).

The module comes from PYTHONPATH (build/python); the CLI from PATINA_BINARY (build/patina).
"""
import os
import pathlib
import shutil
import subprocess
import tempfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("PATINA_BUILD_DIR", ROOT / "build"))
PATINA = pathlib.Path(os.environ.get("PATINA_BINARY", BUILD / "patina"))

import patina  # noqa: E402  (fails loudly when the module is not on PYTHONPATH)

# the shape graph on the small bunny with two levels: every node type of the shape path in seconds
SMALL = {"inputs": {"mesh": str(ROOT / "data" / "bunny_small.obj")}, "set": {"surface.levels": 2}}


def cli_args(inputs, set):  # noqa: A002 (the keyword of graph.run)
    sets = set
    args = []
    for k, v in inputs.items():
        args += ["--input", "%s=%s" % (k, v)]
    for k, v in sets.items():
        args += ["--set", "%s=%s" % (k, v)]
    return args


def run_cli(*args, check=True):
    proc = subprocess.run([str(PATINA), *map(str, args)], capture_output=True, text=True)
    if check and proc.returncode != 0:
        raise AssertionError("patina %s failed (%d):\n%s" % (" ".join(map(str, args)), proc.returncode, proc.stderr))
    return proc


@pytest.fixture
def workdir():
    """A folder under /tmp, removed when the test passes (kept with PATINA_KEEP_TEST_DIRS=1)."""
    d = pathlib.Path(tempfile.mkdtemp(prefix="patina-py-"))
    yield d
    if not os.environ.get("PATINA_KEEP_TEST_DIRS"):
        shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def small_run(tmp_path_factory):
    """The shape graph on bunny_small, computed once by Python into its own cache."""
    cache = tmp_path_factory.mktemp("small-cache")
    g = patina.load_graph(ROOT / "graphs" / "shape.yaml")
    return g.run(cache_dir=cache, out_dir=cache / "out", **SMALL)
