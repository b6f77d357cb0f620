#!/usr/bin/env python3
"""Synthesis speed, side by side in one run: our γ-iteration against SLICOT's SB10AD (slycot, what
python-control's mixsyn calls) on the same augmented plant. Run by hand, not in CI, on a quiet
machine (other processes inflate either side):

    cargo build --release
    /work/venv/bin/python benches/hinf_vs_python_control.py [CASE ...]

Same work on both sides: from the augmented plant to the controller. Ours is the JSON's
`gamma_iteration_time_s` (measured in-process: Riccati tests, central controllers and the
Hamiltonian certification of every accepted γ; no plant building, plotting or process start);
SLICOT's is the sb10ad call alone, once with gtol = 0 as mixsyn runs it and once with gtol = 1e-2
(the setting that gives a sound controller here). Both sides: best of REPEAT runs, one thread
each (SLICOT through the reference BLAS of the venv; ours is single-threaded).

Each side's result is checked before its time is printed: both closed loops stable, ours within
its certified γ, SLICOT gtol 1e-2 between our norm and its own γ. A failed check exits non-zero."""

import json
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
import control  # noqa: E402
from slycot import sb10ad  # noqa: E402
from control_common import diag, dwt_bin, ss, stable, sweep_norm  # noqa: E402

REPEAT = 3


def ours(case):
    best, s, d = float("inf"), None, None
    for _ in range(REPEAT):
        with tempfile.TemporaryDirectory() as tmp:
            dump = Path(tmp) / "design.json"
            out = subprocess.run(
                [dwt_bin(), "controller", case, "--json", "-o", tmp, "--dump", str(dump),
                 "--set", "control.sampled_norm_tol=100"],
                capture_output=True, text=True, check=True,
            )
            s = json.loads(out.stdout)
            d = json.loads(dump.read_text())
        best = min(best, s["gamma_iteration_time_s"])
    return best, s, d


def slicot(P, n_exc, gtol):
    n = P.A.shape[0]
    best, out = float("inf"), None
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        out = sb10ad(n, P.ninputs, P.noutputs, n_exc, n_exc, 1e100, P.A, P.B, P.C, P.D, gtol=gtol)
        best = min(best, time.perf_counter() - t0)
    return best, out[0], control.ss(*out[5:9])


def main(cases):
    failed = False
    for case in cases:
        t_ours, s, d = ours(case)
        n_exc = s["n_exciters"]
        G = ss(d["plant"])
        WP, WU, WG = (diag(d["weights"][k]) for k in ("w_p", "w_u", "w_g"))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            P = control.augw(G, WP, WU, WG)
            runs = {g: slicot(P, n_exc, g) for g in (0.0, 1e-2)}
        cl = P.lft(ss(d["controller"]), n_exc, n_exc)
        ok = stable(cl)
        our_norm = sweep_norm(cl) if ok else float("inf")
        ok = ok and our_norm <= s["gamma"] * (1 + 1e-6)
        print(f"{case}: {n_exc} exciters, {s['augmented_states']} augmented states, "
              f"bound {s['gamma_lower_bound']:.6f}")
        print(f"  dwt      {t_ours:.3f} s  gamma {s['gamma']:.6f} achieved {our_norm:.6f}  "
              f"{'ok' if ok else 'CHECK FAILED'}")
        failed |= not ok
        for gtol, (t, gam, scl) in runs.items():
            st = stable(scl)
            theirs = sweep_norm(scl) if st else float("inf")
            sound = st and theirs <= gam * (1 + 1e-6) and theirs >= our_norm * (1 - 1e-4)
            print(f"  SB10AD   {t:.3f} s  gtol {gtol:g}: gamma {gam:.6f} achieved {theirs:.6f}  "
                  f"{'sound' if sound else 'NOT SOUND (gamma not met)'}  ratio SB10AD/dwt {t / t_ours:.1f}x")
            if gtol > 0 and "experimental" not in case:
                failed |= not sound
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main(sys.argv[1:] or ["paper-plate"])
