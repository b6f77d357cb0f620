#!/usr/bin/env python3
"""AIC + LU + solve for 800 boxes at one (M, k): PanelAero against dwt, side by side, printing the ratio.

Run by hand (not in CI), from the repository root, with PanelAero installed:
    .venv/bin/python benches/aic_vs_panelaero.py [--repeats 3]
It builds dwt's `aic_timing` example (cargo build --release --example aic_timing) and times the same
work on both sides, for PanelAero's default parabolic kernel and for the quartic one: the normalwash
matrix (PanelAero: VLM.calc_Ajj + DLM.calc_Ajj; dwt: normalwash_matrix), its LU factorisation
(PanelAero's users at their best: scipy.linalg.lu_factor rather than the full inverse calc_Qjj forms;
dwt: faer) and the solve for the rigid pitch and plunge normalwash (two right-hand sides). Each side's
pitch CL must agree with the other's to 0.5 %, or the script fails. Then it times the whole GAF set of the
paper plate (examples/gaf_timing.rs). The mesh: AR-4 rectangular wing, c = 1, 40 spanwise x 20 chordwise
boxes, M 0.5, k = 0.1 (omega b/V, b = 0.5; PanelAero's k = omega/V = 0.2).

Threads: dwt assembles on every core (rayon) and factors on one; PanelAero's kernel is numpy element-wise
code on one core, and only its LU goes through BLAS threads. The script prints both thread counts, the
wall-clock ratio and the per-core ratio (each side's time times the cores it used). Compare on an idle
machine.
"""
import argparse
import copy
import json
import os
import subprocess
import sys
import time

import numpy as np
import scipy.linalg
from panelaero import DLM, VLM

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "tests", "python"))
from aero_common import panelaero_grid_rectangle  # noqa: E402


K_OMEGA_V = 0.2  # PanelAero's k = omega / V for our k = omega b / V = 0.1, b = 0.5
X_REF = 0.25


def blas_threads():
    try:
        from threadpoolctl import threadpool_info

        return max((p.get("num_threads", 1) for p in threadpool_info()), default=1)
    except ImportError:
        return os.cpu_count() or 1


def time_panelaero(grid, method, repeats):
    """Best wall time of AIC + LU + two solves, and the pitch CL (about X_REF, per radian)."""
    x = grid["offset_j"][:, 0]
    nz = grid["N"][:, 2]
    w = np.stack([nz * (1.0 + 1j * K_OMEGA_V * (x - X_REF)), -1j * K_OMEGA_V * 0.5 * nz], axis=1)
    best, cl = float("inf"), None
    for _ in range(repeats):
        t = time.perf_counter()
        ajj_vlm, _ = VLM.calc_Ajj(aerogrid=copy.deepcopy(grid), Ma=0.5)
        ajj_dlm = DLM.calc_Ajj(aerogrid=copy.deepcopy(grid), Ma=0.5, k=K_OMEGA_V, method=method)
        lu = scipy.linalg.lu_factor(ajj_vlm + ajj_dlm, check_finite=False)
        cp = -scipy.linalg.lu_solve(lu, w, check_finite=False)
        best = min(best, time.perf_counter() - t)
        cl = (cp[:, 0] * grid["A"] * nz).sum() / grid["A"].sum()
    assert np.isfinite(cl)
    return best, cl


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    subprocess.run(
        ["cargo", "build", "--release", "-q", "--example", "aic_timing", "--example", "gaf_timing"], cwd=ROOT, check=True
    )
    exe = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"), "release", "examples", "aic_timing")
    grid = panelaero_grid_rectangle(chord=1.0, span=4.0, n_span=40, n_chord=20)
    assert grid["n"] == 800
    rows = []
    ours_threads = None
    for method in ("parabolic", "quartic"):
        pa, cl_pa = time_panelaero(grid, method, args.repeats)
        out = subprocess.run([exe, "40", "20", method, str(args.repeats)], capture_output=True, text=True, check=True)
        dwt = json.loads(out.stdout.strip().splitlines()[-1])
        ours_threads = dwt["threads"]
        cl_dwt = complex(*dwt["cl_pitch"])
        rel = abs(cl_dwt - cl_pa) / abs(cl_pa)
        if rel > 5e-3:
            sys.exit(f"{method}: pitch CL differs: PanelAero {cl_pa:.5f}, dwt {cl_dwt:.5f} ({rel:.2e}); the timings are void")
        rows.append((method, pa, dwt["aic_s"], dwt["lu_s"] + dwt["solve_s"], dwt["total_s"], pa / dwt["total_s"], cl_pa, cl_dwt))
    peer_threads = 1  # numpy element-wise kernel; BLAS threads only inside the LU
    print(f"threads: dwt {ours_threads} (rayon assembly, sequential LU), PanelAero {peer_threads} "
          f"(BLAS inside its LU: {blas_threads()})")
    print(f"{'kernel':<10} {'PanelAero s':>12} {'dwt AIC s':>10} {'dwt LU+solve s':>15} {'dwt total s':>12} "
          f"{'ratio':>7} {'per core':>9}  pitch CL (PanelAero, dwt)")
    for r in rows:
        per_core = (r[1] * peer_threads) / (r[4] * ours_threads)
        print(f"{r[0]:<10} {r[1]:>12.3f} {r[2]:>10.4f} {r[3]:>15.4f} {r[4]:>12.4f} {r[5]:>6.1f}x {per_core:>8.1f}x"
              f"  {r[6]:.4f}, {r[7]:.4f}")
    # the whole GAF set of the paper plate (built-in case: 10 reduced frequencies, M 0.8)
    gexe = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"), "release", "examples", "gaf_timing")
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
