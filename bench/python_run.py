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
import resource
import pathlib
import shutil
import statistics
import subprocess
import tempfile
import time

import sys

# the CLI re-executes itself with transparent huge pages for the heap (framework/allocator.h);
# the interpreter gets the same setting here, as docs/python.md ("Speed") advises for large scans
if "hugetlb" not in os.environ.get("GLIBC_TUNABLES", "") and not os.environ.get("PATINA_NO_HUGE_PAGES"):
    os.environ["GLIBC_TUNABLES"] = ":".join(filter(None, [os.environ.get("GLIBC_TUNABLES"), "glibc.malloc.hugetlb=1"]))
    os.execv(sys.executable, [sys.executable] + sys.argv)

import patina  # noqa: E402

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


def cpu_children():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def cpu_self():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def cli(cache):
    out = work / "out"
    c0 = cpu_children()
    subprocess.run([args.patina, "run", args.graph, "--input", "mesh=" + args.mesh, "--cache-dir", str(cache),
                    "--out", str(out), "--threads", str(args.threads), "-q"], check=True, capture_output=True)
    cpu[("cli", kind)].append(cpu_children() - c0)
    return json.loads((out / "report.json").read_text())["seconds"]


def py(cache):
    c0, t0 = cpu_self(), time.perf_counter()
    graph.run(inputs={"mesh": args.mesh}, cache_dir=cache, threads=args.threads)
    t = time.perf_counter() - t0
    cpu[("py", kind)].append(cpu_self() - c0)
    return t


times = {(s, k): [] for s in ("cli", "py") for k in ("cold", "warm")}
cpu = {(s, k): [] for s in ("cli", "py") for k in ("cold", "warm")}
for rep in range(args.reps):
    for side, fn in (("cli", cli), ("py", py)) if rep % 2 == 0 else (("py", py), ("cli", cli)):
        cache = work / ("cache-%s-%d" % (side, rep))
        kind = "cold"
        times[(side, kind)].append(fn(cache))
        kind = "warm"
        for _ in range(3):
            times[(side, kind)].append(fn(cache))
        shutil.rmtree(cache)
shutil.rmtree(work, ignore_errors=True)

print("mesh %s, graph %s, %d reps, load average %.1f" % (args.mesh, args.graph, args.reps, os.getloadavg()[0]))
for kind in ("cold", "warm"):
    c, p = statistics.median(times[("cli", kind)]), statistics.median(times[("py", kind)])
    cc, pc = statistics.median(cpu[("cli", kind)]), statistics.median(cpu[("py", kind)])
    print("%s: CLI executor %.3f s, graph.run() %.3f s, ratio %.3f; CPU (CLI: whole process) %.3f s, %.3f s,"
          " ratio %.3f   (cli %s; py %s)"
          % (kind, c, p, p / c, cc, pc, pc / cc, " ".join("%.3f" % x for x in times[("cli", kind)]),
             " ".join("%.3f" % x for x in times[("py", kind)])))
