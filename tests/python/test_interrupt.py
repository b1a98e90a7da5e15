"""Ctrl-C during a run, and the GIL released while nodes compute."""
import os
import signal
import threading
import time

import pytest

import patina
from conftest import ROOT, run_cli

SHAPE = ROOT / "graphs" / "shape.yaml"
# the closed bunny (60K faces): at 1 s the run is in the middle of the graph (load, segmentation
# or resample), seconds before its last node (metrics)
SLOW = {"inputs": {"mesh": str(ROOT / "data" / "bunny_closed.obj")}, "set": {"surface.levels": 3}}


def test_ctrl_c_raises_keyboard_interrupt_at_once_and_the_cache_verifies(workdir):
    g = patina.load_graph(SHAPE)
    sent = []

    def interrupt():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(1.0, interrupt)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        g.run(cache_dir=workdir, **SLOW)
    latency = time.monotonic() - sent[0]
    timer.join()
    assert latency < 1.0, "KeyboardInterrupt %.3f s after SIGINT" % latency
    # while the cancelled run finishes its node and after: every entry is whole
    run_cli("cache", "verify", "--cache-dir", workdir)
    patina.wait_for_cancelled_runs()
    verify = run_cli("cache", "verify", "--cache-dir", workdir)
    assert " 0 damaged" in verify.stdout
    # the cancelled run started no node after the one it was computing
    stored = {line.split()[2] for line in run_cli("cache", "ls", "--cache-dir", workdir).stdout.splitlines()}
    assert "load" in stored and "metrics" not in stored, stored
    # a new run reuses exactly what was stored
    r = g.run(cache_dir=workdir, targets=["normals", "features"], **SLOW)
    assert {n["id"]: n["status"] for n in r.nodes} == {n["id"]: "hit" if n["id"] in stored else "miss" for n in r.nodes}


def test_the_gil_is_released_while_nodes_compute(workdir):
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    mesh = patina.nodes.load_mesh(SLOW["inputs"]["mesh"])["mesh"]
    t.start()
    start = time.monotonic()
    patina.nodes.smooth_normals(mesh, iterations=400)
    end = time.monotonic()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # a thread holding the GIL for the whole call would leave the counter stuck
    assert end - start > 0.05, "the call was too short to tell"
    assert len(during) > (end - start) / 0.01, "%d ticks in %.3f s" % (len(during), end - start)
