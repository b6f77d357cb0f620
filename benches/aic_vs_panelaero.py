#!/usr/bin/env python3
"""AIC + LU for 800 boxes at one (M, k): PanelAero against dwt, side by side, printing the ratio.

Run by hand (not in CI), from the repository root, with PanelAero installed:
    .venv/bin/python benches/aic_vs_panelaero.py [--repeats 3]
It builds dwt's `aic_timing` example (cargo build --release --example aic_timing), times
PanelAero's calc_Qjj (VLM + DLM + inverse, parabolic kernel: its default) and the same with its
quartic kernel, then dwt's normalwash matrix + LU for the same mesh and kernels, and prints the
ratios, then times the whole GAF set of the paper plate (examples/gaf_timing.rs). The mesh: AR-4 rectangular wing, c = 1, 40 spanwise x 20 chordwise boxes, M 0.5,
k = 0.1 (omega b/V, b = 0.5; PanelAero's k = omega/V = 0.2). Both use every core of the machine
(numpy's BLAS and rayon); compare on an idle machine.
"""
import argparse
import copy
import json
import os
import subprocess
import sys
import time

import numpy as np
from panelaero import DLM, VLM

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "tests", "python"))
from aero_common import panelaero_grid_rectangle  # noqa: E402


def time_panelaero(grid, method, repeats):
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        ajj_vlm, _ = VLM.calc_Ajj(aerogrid=copy.deepcopy(grid), Ma=0.5)
        ajj_dlm = DLM.calc_Ajj(aerogrid=copy.deepcopy(grid), Ma=0.5, k=0.2, method=method)
        qjj = -np.linalg.inv(ajj_vlm + ajj_dlm)
        best = min(best, time.perf_counter() - t)
        assert np.all(np.isfinite(qjj))
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    subprocess.run(
        ["cargo", "build", "--release", "-q", "--example", "aic_timing", "--example", "gaf_timing"], cwd=ROOT, check=True
    )
    exe = os.path.join(ROOT, "target", "release", "examples", "aic_timing")
    grid = panelaero_grid_rectangle(chord=1.0, span=4.0, n_span=40, n_chord=20)
    assert grid["n"] == 800
    rows = []
    for method, ours in (("parabolic", "parabolic"), ("quartic", "quartic")):
        pa = time_panelaero(grid, method, args.repeats)
        out = subprocess.run([exe, "40", "20", ours, str(args.repeats)], capture_output=True, text=True, check=True)
        dwt = json.loads(out.stdout.strip().splitlines()[-1])
        rows.append((method, pa, dwt["aic_s"], dwt["lu_s"], dwt["total_s"], pa / dwt["total_s"]))
    print(f"{'kernel':<10} {'PanelAero s':>12} {'dwt AIC s':>10} {'dwt LU s':>9} {'dwt total s':>12} {'ratio':>7}")
    for r in rows:
        print(f"{r[0]:<10} {r[1]:>12.3f} {r[2]:>10.4f} {r[3]:>9.4f} {r[4]:>12.4f} {r[5]:>7.1f}x")
    # the whole GAF set of the paper plate (built-in case: 10 reduced frequencies, M 0.8)
    gexe = os.path.join(ROOT, "target", "release", "examples", "gaf_timing")
    best = None
    for _ in range(args.repeats):
        g = json.loads(subprocess.run([gexe], capture_output=True, text=True, check=True).stdout.strip())
        best = g if best is None or g["total_s"] < best["total_s"] else best
    print(
        f"paper-plate GAF set: {best['n_k']} reduced frequencies, {best['n_boxes']} boxes (half span + image), "
        f"{best['n_modes']} modes: {best['total_s']:.3f} s (target < 1 s)"
    )


if __name__ == "__main__":
    main()
