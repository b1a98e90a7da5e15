#!/usr/bin/env python3
"""graph.run() inside a running interpreter against the CLI's executor time, warm and cold.

    PYTHONPATH=build/python python3 bench/python_run.py [--mesh data/bunny_closed.obj] [--reps 3]

The CLI's figure is the executor's own total (report.json `seconds`: keys, cache, nodes; no
process start, graph parse or report writing); Python's is the wall time of `graph.run()`
(which also parses the graph again with its overrides). Cold: a fresh cache folder per run,
both sides; warm: the same runs again on the filled folder. Runs alternate so that a machine
shared with other work loads both alike; the medians are printed with their ratio.
"""
import argparse
import json
import os
import pathlib
import shutil
import statistics
import subprocess
import tempfile
import time

import patina

ROOT = pathlib.Path(__file__).resolve().parents[1]
ap = argparse.ArgumentParser()
ap.add_argument("--mesh", default=str(ROOT / "data" / "bunny_closed.obj"))
ap.add_argument("--graph", default=str(ROOT / "graphs" / "shape.yaml"))
ap.add_argument("--patina", default=str(ROOT / "build" / "patina"))
ap.add_argument("--reps", type=int, default=3)
ap.add_argument("--threads", type=int, default=0)
args = ap.parse_args()

work = pathlib.Path(tempfile.mkdtemp(prefix="patina-pybench-"))
graph = patina.load_graph(args.graph)


def cli(cache):
    out = work / "out"
    subprocess.run([args.patina, "run", args.graph, "--input", "mesh=" + args.mesh, "--cache-dir", str(cache),
                    "--out", str(out), "--threads", str(args.threads), "-q"], check=True, capture_output=True)
    return json.loads((out / "report.json").read_text())["seconds"]


def py(cache):
    t0 = time.perf_counter()
    graph.run(inputs={"mesh": args.mesh}, cache_dir=cache, threads=args.threads)
    return time.perf_counter() - t0


times = {("cli", "cold"): [], ("py", "cold"): [], ("cli", "warm"): [], ("py", "warm"): []}
for rep in range(args.reps):
    for side, fn in (("cli", cli), ("py", py)) if rep % 2 == 0 else (("py", py), ("cli", cli)):
        cache = work / ("cache-%s-%d" % (side, rep))
        times[(side, "cold")].append(fn(cache))
        for _ in range(3):
            times[(side, "warm")].append(fn(cache))
        shutil.rmtree(cache)
shutil.rmtree(work, ignore_errors=True)

print("mesh %s, graph %s, %d reps, load average %.1f" % (args.mesh, args.graph, args.reps, os.getloadavg()[0]))
for kind in ("cold", "warm"):
    c, p = statistics.median(times[("cli", kind)]), statistics.median(times[("py", kind)])
    print("%s: CLI executor %.3f s, graph.run() %.3f s, ratio %.3f   (cli %s; py %s)"
          % (kind, c, p, p / c, " ".join("%.3f" % x for x in times[("cli", kind)]),
             " ".join("%.3f" % x for x in times[("py", kind)])))
