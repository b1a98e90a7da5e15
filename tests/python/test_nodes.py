"""Every catalogue node as a Python function with the YAML's parameters, defaults and checks."""
import inspect
import json

import numpy as np
import pytest

import patina
from conftest import SMALL, run_cli


def catalogue():
    return patina.nodes.catalogue()["nodes"]


def test_the_catalogue_is_what_patina_nodes_json_prints():
    assert patina.nodes.catalogue() == json.loads(run_cli("nodes", "--json").stdout)


def out_of_range(p):
    """A value the parameter refuses, or None when every value of its kind is allowed."""
    if p["kind"] in ("int", "real"):
        if "min" in p:
            return p["min"] - 1
        if "max" in p:
            return p["max"] + 1
        return None
    if p["kind"] == "bool":
        return "maybe"
    if p["kind"] == "choice":
        return "no-such-choice"
    return None


def yaml_message(node_type, name, value):
    """What the graph loader says about `name: value` on a node of this type (after the place)."""
    text = "nodes:\n  n: {type: %s, params: {%s: %s}}\n" % (node_type, name, json.dumps(value))
    with pytest.raises(patina.ConfigError) as err:
        patina.load_graph_text(text, "<walk>")
    for line in str(err.value).splitlines():
        if "parameter '%s'" % name in line:
            return line.split("(%s): " % node_type, 1)[1]
    raise AssertionError("no message about %s in:\n%s" % (name, err.value))


@pytest.mark.parametrize("entry", catalogue(), ids=lambda e: e["type"])
def test_every_node_is_a_function_with_its_declared_inputs_and_parameters(entry):
    fn = getattr(patina.nodes, entry["type"].replace("-", "_"))
    sig = inspect.signature(fn)
    ports = [p["name"] for p in entry["inputs"]]
    names = ports + [p["name"] for p in entry["params"] if p["name"] not in ports] + ["params"]
    assert list(sig.parameters) == names
    for p in entry["params"]:
        if p["name"] not in ports:
            assert sig.parameters[p["name"]].default == p["default"]
        assert p["name"] in fn.__doc__
    checked = 0
    for p in entry["params"]:
        bad = out_of_range(p)
        if bad is None:
            continue
        # refused before any input is looked at, with the words of the graph loader
        with pytest.raises(patina.ConfigError) as err:
            fn(params={p["name"]: bad})
        assert str(err.value) == "%s: %s" % (entry["type"], yaml_message(entry["type"], p["name"], bad))
        checked += 1
    assert checked > 0 or all(out_of_range(p) is None for p in entry["params"])
    with pytest.raises(patina.ConfigError, match="unknown parameter 'no_such_param'"):
        fn(no_such_param=1)
    required = [p for p in entry["inputs"] if not p.get("optional")]
    if required:
        with pytest.raises(TypeError, match="missing input '%s' \\(%s\\)" % (required[0]["name"], required[0]["type"])):
            fn()


def test_a_node_called_directly_equals_the_graphs_value(small_run):
    mesh = small_run["load.mesh"]
    normals = patina.nodes.smooth_normals(mesh, iterations=10)
    assert normals.values.tobytes() == small_run["normals.normals"].values.tobytes()
    features = patina.nodes.detect_features(mesh, angle_deg=45)
    pn = patina.nodes.normal_cvt(mesh, normals, constraints=features)
    assert pn.labels.tobytes() == small_run["pn.partition"].labels.tobytes()
    loaded = patina.nodes.load_mesh(SMALL["inputs"]["mesh"], repair=True)["mesh"]
    assert loaded.vertices.tobytes() == mesh.vertices.tobytes()


def test_inputs_of_the_wrong_type_are_refused(small_run):
    with pytest.raises(TypeError, match=r"smooth-normals: input 'mesh' takes a TriMesh, got a Partition"):
        patina.nodes.smooth_normals(small_run["pn.partition"])
    with pytest.raises(TypeError, match=r"expected a patina.Value, got a ndarray"):
        patina.nodes.smooth_normals(np.zeros((3, 3)))


def test_several_outputs_come_back_as_a_dict(small_run):
    out = patina.nodes.resample(small_run["load.mesh"], small_run["clean.partition"], small_run["coarse"],
                                small_run["quads"], levels=2)
    assert set(out) == {"surface", "finest"}
    assert out["finest"].vertices.tobytes() == small_run["surface.finest"].vertices.tobytes()
    levels = out["surface"].levels
    assert len(levels) == 2 and levels[0]["faces"].shape[1] == 4
