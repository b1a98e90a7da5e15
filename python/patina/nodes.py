"""Every node of the catalogue as a function: ``patina.nodes.normal_cvt(mesh, normals, **params)``.

The functions are made from the registry (the node's NodeSpec): inputs in port order, then the
parameters by name with the defaults, bounds and checks of the YAML (one declaration per
parameter). A node with one output returns its value; one with several returns a dict by port.
A parameter whose name is also an input's (load-mesh's `texture`) is given in
``params={...}``, which takes every parameter.
"""
import inspect as _inspect

from . import _patina


def catalogue():
    """What ``patina nodes --json`` prints: every node's ports, parameters and docs."""
    return _patina.catalogue()


def _function_name(node_type):
    return node_type.replace("-", "_")


def _make(entry):
    node_type = entry["type"]

    def call(*inputs, params=None, **kwargs):
        return _patina.call_node(node_type, inputs, kwargs, params or {})

    params = []
    ports = {port["name"] for port in entry["inputs"]}
    for port in entry["inputs"]:
        default = None if port.get("optional") else _inspect.Parameter.empty
        params.append(_inspect.Parameter(port["name"], _inspect.Parameter.POSITIONAL_OR_KEYWORD, default=default))
    for p in entry["params"]:
        if p["name"] not in ports:
            params.append(_inspect.Parameter(p["name"], _inspect.Parameter.KEYWORD_ONLY, default=p["default"]))
    params.append(_inspect.Parameter("params", _inspect.Parameter.KEYWORD_ONLY, default=None))
    call.__signature__ = _inspect.Signature(params)
    call.__name__ = _function_name(node_type)
    call.__qualname__ = call.__name__
    lines = [entry.get("doc", ""), "", "Inputs:"]
    for port in entry["inputs"]:
        lines.append("  %s (%s%s): %s" % (port["name"], port["type"], ", optional" if port.get("optional") else "",
                                          port.get("doc", "")))
    lines += ["", "Outputs:"]
    for port in entry["outputs"]:
        lines.append("  %s (%s): %s" % (port["name"], port["type"], port.get("doc", "")))
    if entry["params"]:
        lines += ["", "Parameters:"]
        for p in entry["params"]:
            where = " (in params={...})" if p["name"] in ports else ""
            lines.append("  %s = %r%s: %s" % (p["name"], p["default"], where, p.get("doc", "")))
    call.__doc__ = "\n".join(lines)
    call.node_type = node_type
    return call


def _install():
    names = []
    for entry in _patina.catalogue()["nodes"]:
        fn = _make(entry)
        globals()[fn.__name__] = fn
        names.append(fn.__name__)
    return names


__all__ = ["catalogue"] + _install()
