"""The example of docs/python.md runs and writes its plots."""
import os
import subprocess
import sys

from conftest import ROOT


def test_the_docs_example_runs_and_writes_its_plots(workdir):
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(ROOT / "docs" / "examples" / "shape_histograms.py"),
                           "--out", str(workdir / "plots"), "--cache-dir", str(workdir / "cache")],
                          capture_output=True, text=True, env=env, timeout=240)
    assert proc.returncode == 0, proc.stderr
    png = workdir / "plots" / "shape_numbers_valences.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
    assert "regular interior vertices" in proc.stdout
    # the histogram from the arrays is the one the metrics node reports
    assert "(report.json: the same)" in proc.stdout, proc.stdout
