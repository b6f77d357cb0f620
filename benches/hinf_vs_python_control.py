#!/usr/bin/env python3
"""Synthesis speed, side by side in one run: our `dwt controller` against python-control's mixsyn
(SLICOT SB10AD via slycot) on the same plant and weights. Run by hand, not in CI:

    cargo build --release
    .venv/bin/python benches/hinf_vs_python_control.py [CASE ...]

For each case it prints both synthesis times, the ratio, and both achieved closed-loop norms
(one frequency sweep for both)."""

import json
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
import control  # noqa: E402
from control_common import diag, dwt_bin, ss, sweep_norm  # noqa: E402


def main(cases):
    for case in cases:
        with tempfile.TemporaryDirectory() as tmp:
            dump = Path(tmp) / "design.json"
            t0 = time.perf_counter()
            out = subprocess.run(
                [dwt_bin(), "controller", case, "--json", "-o", tmp, "--dump", str(dump)],
                capture_output=True, text=True, check=True,
            )
            wall = time.perf_counter() - t0
            s = json.loads(out.stdout)
            d = json.loads(dump.read_text())
        G = ss(d["plant"])
        WP, WU, WG = (diag(d["weights"][k]) for k in ("w_p", "w_u", "w_g"))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            K, CL, info = control.mixsyn(G, WP, WU, WG)
            t_mixsyn = time.perf_counter() - t0
            P = control.augw(G, WP, WU, WG)
        ours = sweep_norm(P.lft(ss(d["controller"]), s["n_exciters"], s["n_exciters"]))
        theirs = sweep_norm(CL)
        print(f"{case}: {s['n_exciters']} exciters, {s['augmented_states']} augmented states")
        print(f"  dwt     synthesis {s['synthesis_time_s']:.3f} s (process {wall:.3f} s), "
              f"gamma {s['gamma']:.6f}, achieved {ours:.6f}")
        print(f"  mixsyn  synthesis {t_mixsyn:.3f} s, gamma {info[0]:.6f}, achieved {theirs:.6f}")
        print(f"  speed ratio mixsyn / dwt = {t_mixsyn / s['synthesis_time_s']:.1f}x "
              f"(whole dwt process: {t_mixsyn / wall:.1f}x)")


if __name__ == "__main__":
    main(sys.argv[1:] or ["paper-plate"])
