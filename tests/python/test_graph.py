"""Graphs from Python: the CLI's results bit for bit, one cache shared both ways, errors with places."""
import json

import numpy as np
import pytest

import patina
from conftest import ROOT, SMALL, cli_args, run_cli

SHAPE = ROOT / "graphs" / "shape.yaml"


def all_arrays(value):
    """Every array of a value's fields (nested lists and dicts included), in a fixed order."""
    out = []

    def walk(name, x):
        if isinstance(x, np.ndarray):
            out.append((name, x))
        elif isinstance(x, dict):
            for k in sorted(x):
                walk(name + "." + k, x[k])
        elif isinstance(x, (list, tuple)):
            for i, e in enumerate(x):
                walk("%s[%d]" % (name, i), e)
        elif isinstance(x, float):
            out.append((name, np.array([x])))

    if isinstance(value, dict):  # Metrics
        out.append(("json", np.frombuffer(json.dumps(value, sort_keys=True).encode(), dtype=np.uint8)))
    else:
        for f in value.fields:
            walk(f, getattr(value, f))
    return out


def assert_same_value(a, b, where):
    xa, xb = all_arrays(a), all_arrays(b)
    assert [n for n, _ in xa] == [n for n, _ in xb], where
    assert xa, where + ": no arrays compared"
    for (n, x), (_, y) in zip(xa, xb):
        assert x.dtype == y.dtype and x.shape == y.shape, "%s.%s" % (where, n)
        # bitwise: NaN == NaN, and -0.0 differs from 0.0
        assert x.tobytes() == y.tobytes(), "%s.%s differs" % (where, n)


def outputs_of(graph):
    cat = {e["type"]: e for e in patina.nodes.catalogue()["nodes"]}
    return ["%s.%s" % (nid, p["name"]) for nid, t in graph.nodes.items() for p in cat[t]["outputs"]]


def test_every_value_equals_the_cli_run_bit_for_bit_and_the_cache_is_shared_both_ways(workdir, small_run):
    g = patina.load_graph(SHAPE)
    # the CLI computes into its own cache; Python reads every value from it: all hits
    run_cli("run", SHAPE, *cli_args(**SMALL), "--cache-dir", workdir / "cli-cache", "--out", workdir / "out", "-q")
    from_cli = g.run(cache_dir=workdir / "cli-cache", **SMALL)
    assert {n["status"] for n in from_cli.nodes} == {"hit"}
    assert [n["key"] for n in from_cli.nodes] == [n["key"] for n in small_run.nodes]
    for spec in outputs_of(g):
        assert_same_value(small_run[spec], from_cli[spec], spec)
    # the other way: the CLI on the cache Python filled computes nothing
    report = workdir / "out2"
    run_cli("run", SHAPE, *cli_args(**SMALL), "--cache-dir", small_run.cache_dir, "--out", report, "-q")
    statuses = {n["id"]: n["cache"] for n in json.loads((report / "report.json").read_text())["nodes"]}
    assert set(statuses.values()) == {"hit"}, statuses
    assert set(statuses) == set(g.nodes)


def test_results_are_addressed_like_on_the_cli(small_run):
    finest = small_run["surface.finest"]
    assert finest.type == "TriMesh"
    assert small_run["quads"].type == "QuadMesh"  # one output: the node id alone
    with pytest.raises(patina.ConfigError, match=r"node 'surface' has several outputs; write surface.PORT \(surface, finest\)"):
        small_run["surface"]
    with pytest.raises(patina.ConfigError, match=r"no node 'nope' in shape.yaml"):
        small_run["nope.mesh"]
    with pytest.raises(patina.ConfigError, match=r"has no output 'mesh'"):
        small_run["quads.mesh"]
    metrics = small_run["metrics.metrics"]
    assert isinstance(metrics, dict) and metrics, "Metrics arrive as plain dicts"


def test_set_values_are_checked_like_the_cli_set(workdir):
    g = patina.load_graph(SHAPE)
    with pytest.raises(patina.ConfigError) as py_err:
        g.run(cache_dir=workdir, inputs=SMALL["inputs"], set={"surface.levels": 0})
    cli = run_cli("run", SHAPE, "--set", "surface.levels=0", "--cache-dir", workdir, check=False)
    assert cli.returncode == 2
    assert str(py_err.value) == cli.stderr.strip()


def test_a_bad_graph_raises_with_file_line_and_column(workdir):
    bad = workdir / "bad.yaml"
    bad.write_text("inputs:\n  mesh: m.obj\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}}\n"
                   "  n: {type: smooth-normals, in: {mesh: load.mesh}, params: {iterations: -3}}\n")
    with pytest.raises(patina.ConfigError) as err:
        patina.load_graph(bad)
    cli = run_cli("graph", "dot", bad, check=False)
    assert cli.returncode == 2
    assert str(err.value) == cli.stderr.strip()
    assert str(err.value).startswith(str(bad) + ":5:") or ("bad.yaml:5:" in str(err.value)), str(err.value)
    with pytest.raises(patina.ConfigError, match=r"<text>:1:\d+: .*unknown"):
        patina.load_graph_text("nodez: {}\n", "<text>")


def test_a_failing_node_raises_its_message(workdir):
    broken = workdir / "broken.obj"
    broken.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    g = patina.load_graph(SHAPE)
    with pytest.raises(patina.InvalidInput, match=r"node 'load' \(load-mesh\) failed: .*broken.obj"):
        g.run(inputs={"mesh": broken}, cache_dir=workdir / "c")


def test_a_mesh_made_in_python_is_a_graph_input(workdir, small_run):
    loaded = small_run["load.mesh"]
    mesh = patina.mesh(loaded.vertices, loaded.faces)
    g = patina.load_graph(SHAPE)
    r = g.run(inputs={"mesh": mesh}, set=SMALL["set"], cache_dir=workdir, targets=["normals"])
    assert np.array_equal(r["load.mesh"].vertices, loaded.vertices)
    assert np.array_equal(r["load.mesh"].faces, loaded.faces)
    assert np.array_equal(r["normals.normals"].values, small_run["normals.normals"].values)


def test_a_graph_from_text_runs_with_its_overrides(workdir):
    text = ("inputs:\n  mesh: %s\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}}\n"
            "  normals: {type: smooth-normals, in: {mesh: load.mesh}, params: {iterations: 3}}\n"
            % (ROOT / "data" / "fandisk.obj"))
    g = patina.load_graph_text(text, "<text>")
    r = g.run(inputs={"mesh": ROOT / "data" / "bunny_small.obj"}, set={"normals.iterations": 10}, cache_dir=workdir)
    mesh = r["load.mesh"]
    assert mesh.source_name == "bunny_small.obj"
    assert r["normals"].values.tobytes() == patina.nodes.smooth_normals(mesh, iterations=10).values.tobytes()
    with pytest.raises(patina.ConfigError, match="no parameter 'nope'"):
        g.run(set={"normals.nope": 1}, cache_dir=workdir)
