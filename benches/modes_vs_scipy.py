#!/usr/bin/env python3
"""Modal analysis speed: dwt's shift-invert block Lanczos against scipy's eigsh on the same matrices.

Run by hand (not in CI), from the repository root, with numpy and scipy installed:

    cargo build --release --workspace && cargo build --release --example solve_mtx
    python3 benches/modes_vs_scipy.py [--elements 40] [--modes 20]

Builds a 40 x 40-element MITC4 cantilever plate (bending DOFs only: tx, ty, rz constrained, so
3 DOFs per node, about 5000 in all), exports its K and M with `dwt modes --export-matrices`,
then times on the same exported matrices, best of five runs each:
  - dwt: `examples/solve_mtx` (faer sparse Cholesky + block Lanczos, eigen solve only),
  - scipy: `eigsh(K, k, M, sigma=0, which="LM")` (SuperLU shift-invert ARPACK), once with SuperLU's
    default column ordering and once as its users would at their best for a symmetric positive
    definite K: SuperLU's symmetric mode (MMD on A + Aᵀ, diagonal pivoting) passed to eigsh as OPinv,
and prints the times, the ratio dwt / (best scipy), the wall time of the whole `dwt modes` run
(assembly included), and the largest relative frequency difference (the script fails above 1e-6: the
timings would compare different work). Both sides run on one core (faer sequential, SuperLU serial).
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
    dwt = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"), "release", "dwt")
    solve = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"), "release", "examples", "solve_mtx")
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
        def default_ordering():
            return scipy.sparse.linalg.eigsh(K, k=a.modes, M=M, sigma=0, which="LM")[0]

        def symmetric_mode():
            lu = scipy.sparse.linalg.splu(
                K, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options=dict(SymmetricMode=True)
            )
            op = scipy.sparse.linalg.LinearOperator(K.shape, matvec=lu.solve, dtype=K.dtype)
            return scipy.sparse.linalg.eigsh(K, k=a.modes, M=M, sigma=0, which="LM", OPinv=op)[0]

        f_ours = np.array(ours["frequencies_hz"])
        peers = {}
        for name, fn in (("default ordering", default_ordering), ("symmetric mode", symmetric_mode)):
            best = float("inf")
            for _ in range(a.repeats):
                t0 = time.perf_counter()
                w2 = fn()
                best = min(best, time.perf_counter() - t0)
            f_scipy = np.sqrt(np.sort(w2)) / (2 * np.pi)
            d = np.max(np.abs(f_ours - f_scipy) / f_scipy)
            if d > 1e-6:
                sys.exit(f"scipy ({name}) and dwt frequencies differ by {d:.2e}: the timings are void")
            peers[name] = (best, d)
        best = min(t for t, _ in peers.values())
        diff = max(d for _, d in peers.values())
        print(f"plate {a.elements} x {a.elements} elements: {K.shape[0]} DOFs, {K.nnz} nonzeros, {a.modes} modes")
        print(f"dwt   eigen solve (examples/solve_mtx): {ours['time_s']:.4f} s  ({ours['method']})")
        for name, (t, _) in peers.items():
            print(f"scipy eigsh sigma=0 (SuperLU {name} + ARPACK): {t:.4f} s")
        print(f"ratio dwt / best scipy: {ours['time_s'] / best:.2f} (below 1: dwt faster)")
        print(f"dwt modes wall time incl. process start, assembly, export: {wall:.3f} s "
              f"(in-process solve_time_s {report['solve_time_s']:.4f} s)")
        print(f"largest relative frequency difference: {diff:.2e}")
        print(f"first frequencies [Hz]: {np.round(f_ours[:6], 4).tolist()}")


if __name__ == "__main__":
    main()
