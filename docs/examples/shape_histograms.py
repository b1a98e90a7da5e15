"""Notebook-style example (docs/python.md): run the shape graph on a scan from Python, plot the
quality of the quad domain M_H0 (shape numbers, valences) and, when PyVista is installed, show
the normal-based partition P_N on the mesh.

    PYTHONPATH=build/python python3 docs/examples/shape_histograms.py --out out/py-example
    PYTHONPATH=build/python python3 docs/examples/shape_histograms.py --mesh data/fandisk.obj --levels 3

Each "cell" below is a few lines, as in a Jupyter notebook.
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files, no window (remove in a notebook)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import patina  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("--mesh", default=str(ROOT / "data" / "bunny_small.obj"), help="the scan")
ap.add_argument("--levels", type=int, default=2, help="levels of the multiresolution surface")
ap.add_argument("--out", default="out/py-example", help="folder for the plots")
ap.add_argument("--cache-dir", default=None, help="cache folder (default: the CLI's, beside the graph)")
args = ap.parse_args()
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# --- 1. load the scan and run the shape graph (values shared with `patina run` through the cache)
graph = patina.load_graph(ROOT / "graphs" / "shape.yaml")
result = graph.run(inputs={"mesh": args.mesh}, set={"surface.levels": args.levels}, cache_dir=args.cache_dir)
for n in result.nodes:
    print("%-10s %-16s %-5s %7.3f s" % (n["id"], n["type"], n["status"], n["seconds"]))

# --- 2. the quad domain M_H0: arrays straight from the C++ value (read-only views)
quads = result["quads"]
shape_numbers = quads.shape_numbers  # per quad, 1 = square
valences = quads.valences[quads.on_boundary == 0]  # interior vertices; 4 is regular
metrics = result["metrics.metrics"]  # the report.json fields, a plain dict
print("%d quads, %d coarse faces, %.1f %% regular interior vertices"
      % (len(shape_numbers), len(result["coarse"].faces), 100.0 * np.mean(valences == 4)))

# --- 3. histograms, in the bins of the report (metrics.shape_histogram; inf = a degenerate quad)
edges = np.array([1, 1.1, 1.25, 1.5, 2, 3])
shape_counts = np.bincount(np.searchsorted(edges[1:], shape_numbers, side="right"), minlength=len(edges))
report = metrics["shape_histogram"]
print("shape-number histogram", shape_counts.tolist(),
      "(report.json: %s)" % ("the same" if shape_counts.tolist() == report["counts"] else report["counts"]))
fig, ax = plt.subplots(1, 2, figsize=(9, 3.5))
ax[0].bar(range(len(shape_counts)), shape_counts, color="#4c72b0", tick_label=report["bins"])
ax[0].set_xlabel("shape number (1 = square)")
ax[0].set_ylabel("quads of M_H0")
ax[0].tick_params(axis="x", labelsize=8)
ks, counts = np.unique(valences, return_counts=True)
ax[1].bar(ks, counts, color="#dd8452")
ax[1].set_xlabel("valence of interior vertices")
ax[1].set_xticks(ks)
fig.suptitle(pathlib.Path(args.mesh).name)
fig.tight_layout()
fig.savefig(out / "shape_numbers_valences.png", dpi=100)
print("wrote", out / "shape_numbers_valences.png")

# --- 4. the partition P_N on the mesh (PyVista, when installed)
try:
    import pyvista as pv
except ImportError:
    print("PyVista is not installed: skipping the 3D view of the partition")
else:
    mesh, pn = result["load.mesh"], result["pn.partition"]
    faces = np.hstack([np.full((len(mesh.faces), 1), 3), mesh.faces]).ravel()
    surf = pv.PolyData(np.asarray(mesh.vertices), faces)
    surf.cell_data["region"] = pn.labels
    plotter = pv.Plotter(off_screen=True)
    plotter.add_mesh(surf, scalars="region", cmap="tab20", show_scalar_bar=False)
    plotter.screenshot(str(out / "partition.png"))
    print("wrote", out / "partition.png")
