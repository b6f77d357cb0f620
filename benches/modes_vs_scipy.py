#!/usr/bin/env python3
"""Modal analysis speed: dwt's shift-invert block Lanczos against scipy's eigsh on the same matrices.

Run by hand (not in CI), from the repository root, with numpy and scipy installed:

    cargo build --release --workspace && cargo build --release --example solve_mtx
    python3 benches/modes_vs_scipy.py [--elements 40] [--modes 20]

Builds a 40 x 40-element MITC4 cantilever plate (bending DOFs only: tx, ty, rz constrained, so
3 DOFs per node, about 5000 in all), exports its K and M with `dwt modes --export-matrices`,
then times on the same exported matrices, best of five runs each:
  - dwt: `examples/solve_mtx` (faer sparse Cholesky + block Lanczos, eigen solve only),
  - scipy: `eigsh(K, k, M, sigma=0, which="LM")` (SuperLU shift-invert ARPACK),
and prints both times, the ratio dwt / scipy, the wall time of the whole `dwt modes` run
(assembly included), and the largest relative frequency difference.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy.io
import scipy.sparse.linalg

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

CASE = """[case]
name = "bench-plate"
[structure]
n_modes = {modes}
[fe]
[[fe.materials]]
name = "aluminium"
youngs_modulus_pa = 71.0e9
poisson_ratio = 0.33
density_kg_m3 = 2700.0
[[fe.rectangular_plates]]
length_x_m = 1.0
width_y_m = 1.0
thickness_m = 0.005
material = "aluminium"
elements_x = {n}
elements_y = {n}
[[fe.constraints]]
y_m = 0.0
components = "123456"
[[fe.constraints]]
node_range = [1, 1000000]
components = "126"
[[exciters]]
node = 1
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--elements", type=int, default=40)
    ap.add_argument("--modes", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    dwt = os.path.join(ROOT, "target", "release", "dwt")
    solve = os.path.join(ROOT, "target", "release", "examples", "solve_mtx")
    for exe in (dwt, solve):
        if not os.path.exists(exe):
            sys.exit(f"missing {exe}: cargo build --release --workspace && cargo build --release --example solve_mtx")
    with tempfile.TemporaryDirectory() as tmp:
        case = os.path.join(tmp, "bench.toml")
        with open(case, "w") as f:
            f.write(CASE.format(n=a.elements, modes=a.modes))
        mats = os.path.join(tmp, "mtx")
        t0 = time.perf_counter()
        out = subprocess.run(
            [dwt, "modes", case, "--json", "--no-plots", "-o", os.path.join(tmp, "out"), "--export-matrices", mats],
            check=True, capture_output=True, text=True,
        )
        wall = time.perf_counter() - t0
        report = json.loads(out.stdout)
        ours = json.loads(subprocess.run([solve, mats, str(a.modes), str(a.repeats)],
                                         check=True, capture_output=True, text=True).stdout)
        K = scipy.io.mmread(os.path.join(mats, "K.mtx")).tocsc()
        M = scipy.io.mmread(os.path.join(mats, "M.mtx")).tocsc()
        best = float("inf")
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            w2, _ = scipy.sparse.linalg.eigsh(K, k=a.modes, M=M, sigma=0, which="LM")
            best = min(best, time.perf_counter() - t0)
        f_scipy = np.sqrt(np.sort(w2)) / (2 * np.pi)
        f_ours = np.array(ours["frequencies_hz"])
        diff = np.max(np.abs(f_ours - f_scipy) / f_scipy)
        print(f"plate {a.elements} x {a.elements} elements: {K.shape[0]} DOFs, {K.nnz} nonzeros, {a.modes} modes")
        print(f"dwt   eigen solve (examples/solve_mtx): {ours['time_s']:.4f} s  ({ours['method']})")
        print(f"scipy eigsh sigma=0 (SuperLU + ARPACK): {best:.4f} s")
        print(f"ratio dwt / scipy: {ours['time_s'] / best:.2f}")
        print(f"dwt modes wall time incl. process start, assembly, export: {wall:.3f} s "
              f"(in-process solve_time_s {report['solve_time_s']:.4f} s)")
        print(f"largest relative frequency difference: {diff:.2e}")
        print(f"first frequencies [Hz]: {np.round(f_ours[:6], 4).tolist()}")


if __name__ == "__main__":
    main()
