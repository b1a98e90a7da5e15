"""Patina from Python: run graphs, read every intermediate as NumPy arrays, call node kernels.

    import patina
    g = patina.load_graph("graphs/shape.yaml")
    r = g.run(inputs={"mesh": "data/bunny_small.obj"}, set={"surface.levels": 2})
    r["surface.finest"].vertices        # (n, 3) float64, a read-only view of the C++ mesh
    patina.nodes.smooth_normals(r["load.mesh"], iterations=5)

See docs/python.md for the API, what is a view and what is a copy, and the cache.
"""
import atexit as _atexit

from ._patina import (  # noqa: F401
    ConfigError,
    Error,
    Graph,
    GraphError,
    InvalidInput,
    IoError,
    Result,
    SolverError,
    Value,
    __version__,
    constraints,
    default_cache_dir,
    face_field,
    image,
    load_graph,
    load_graph_text,
    mesh,
    partition,
)
from . import _patina
from . import nodes  # noqa: F401

# A run interrupted by Ctrl-C finishes the node it was computing on its own thread (its
# entry is published whole or not at all); the interpreter waits for it before exiting.
_atexit.register(_patina._join_cancelled_runs)


def wait_for_cancelled_runs():
    """Blocks until runs interrupted by Ctrl-C have finished the node they were computing."""
    _patina._join_cancelled_runs()
