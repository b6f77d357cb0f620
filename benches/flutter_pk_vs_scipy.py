#!/usr/bin/env python3
"""p-k sweep speed: dwt's p-k against the textbook scipy p-k (tests/python/scipy_pk.py) on the
same structure and GAFs: the paper plate with 10 modes, 200 velocities 100-500 m/s, every branch.

Run by hand from the repository root after `cargo build --release`, with numpy and scipy:

    .venv/bin/python benches/flutter_pk_vs_scipy.py

dwt's time is its own solve (`solve_time_s` of the p-k result: sweep, crossings, divergence),
best of five; scipy's is the sweep alone, once. Prints both, the ratio, and the largest difference
between the two sweeps' roots.
"""
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "python"))
from scipy_pk import ScipyPk  # noqa: E402

DWT = os.environ.get("DWT_BIN", str(ROOT / os.environ.get("CARGO_TARGET_DIR", "target") / "release" / "dwt"))


def main():
    out = Path(tempfile.mkdtemp(prefix="dwt-pk-bench-"))
    args = [DWT, "flutter", "paper-plate", "--json", "--no-plots", "-o", str(out), "--method", "pk",
            "--set", "aero.n_modes=10"]
    best = None
    for _ in range(5):
        r = json.loads(subprocess.run(args, capture_output=True, text=True, check=True).stdout)
        t = r["results"][0]["solve_time_s"]
        best = t if best is None else min(best, t)
    report = json.load(open(out / "flutter.json"))["results"][0]
    velocities = [p["velocity_m_s"] for p in report["branches"][0]["points"]]
    rho = report["atmosphere"]["density_kg_m3"]
    ref = ScipyPk(out, rho)
    omegas = [2 * np.pi * f for f in r["vacuum_frequencies_hz"]]
    t0 = time.perf_counter()
    theirs = ref.sweep(velocities, omegas)
    t_scipy = time.perf_counter() - t0
    # compare the oscillatory roots both found (nearest-root tracking may wander off a heavily
    # damped branch, so report the median and the share within 1e-6 as well as the worst)
    diffs = []
    for b, branch in enumerate(report["branches"]):
        for p, s in zip(branch["points"], theirs[b]):
            # only inside the k list: outside it ours continues Q linearly, scipy's spline cubically
            if p["k_in_list"] and p["frequency_hz"] > 0 and abs(s.imag) > 0:
                ours = complex(p["real_part_1_s"], 2 * np.pi * p["frequency_hz"])
                diffs.append(abs(ours - s) / abs(s))
    d = np.array(diffs)
    print(f"p-k, 10 modes x 200 velocities: dwt {1e3 * best:.1f} ms, scipy {1e3 * t_scipy:.0f} ms, "
          f"dwt is {t_scipy / best:.0f} times faster")
    print(f"roots: median relative difference {np.median(d):.1e}, {100 * np.mean(d < 1e-6):.1f} % within 1e-6, "
          f"worst {d.max():.1e}; scipy k iteration unconverged at {ref.unconverged} of {len(velocities) * len(omegas)} points")


if __name__ == "__main__":
    main()
