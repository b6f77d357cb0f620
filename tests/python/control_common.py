"""Shared helpers for the controller tests: run `dwt controller --dump`, rebuild the plant and
weights with python-control, and measure closed-loop H-infinity norms by one frequency sweep."""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import control

ROOT = Path(__file__).resolve().parents[2]


def dwt_bin():
    return os.environ.get("DWT_BIN", str(ROOT / "target" / "release" / "dwt"))


def mat(m):
    """nalgebra's serde form: [column-major data, nrows, ncols]."""
    data, r, c = m
    return np.array(data, dtype=float).reshape(c, r).T


def ss(d):
    return control.ss(mat(d["a"]), mat(d["b"]), mat(d["c"]), mat(d["d"]))


def diag(systems):
    out = ss(systems[0])
    for s in systems[1:]:
        out = control.append(out, ss(s))
    return out


def design(case, tmp_path, extra=()):
    """Run our synthesis; returns (summary JSON, full design dict)."""
    dump = tmp_path / "design.json"
    out = subprocess.run(
        [dwt_bin(), "controller", str(case), "--json", "-o", str(tmp_path / "out"), "--dump", str(dump), *extra],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout), json.loads(dump.read_text())


def sweep_grid(sys):
    """Log grid over the poles' range plus every pole's damped and natural frequency."""
    ev = np.linalg.eigvals(sys.A)
    mags = np.abs(ev[np.abs(ev) > 0])
    lo, hi = min(1.0, mags.min()) * 1e-2, max(1.0, mags.max()) * 1e2
    w = np.logspace(np.log10(lo), np.log10(hi), 3000)
    extra = np.concatenate([ev.imag[ev.imag > 0], np.abs(ev[ev.imag > 0])])
    return np.unique(np.concatenate([w, extra]))


def sweep_norm(sys, refine=True):
    """max over the grid of the largest singular value, refined by a dense local sweep at the peak."""
    A, B, C, D = sys.A, sys.B, sys.C, sys.D
    n = A.shape[0]
    # Hessenberg reduction once, then complex solves per frequency.
    import scipy.linalg as sl

    H, Q = sl.hessenberg(A, calc_q=True)
    QB, CQ = Q.T @ B, C @ Q
    eye = np.eye(n)

    def sig(x):
        return np.linalg.svd(CQ @ np.linalg.solve(1j * x * eye - H, QB) + D, compute_uv=False)[0]

    w = sweep_grid(sys)
    vals = np.array([sig(x) for x in w])
    i = int(np.argmax(vals))
    best = vals[i]
    if refine:
        lo, hi = w[max(i - 1, 0)], w[min(i + 1, len(w) - 1)]
        for x in np.geomspace(lo, hi, 200):
            best = max(best, sig(x))
    return best


def stable(sys):
    return np.max(np.linalg.eigvals(sys.A).real) < 0


def lower_bound(G, WP, WU, WG, n=2000):
    """max over a log grid (1e-3 to 1e5 Hz, plus the plant's pole frequencies) of the pointwise
    mixed-sensitivity bound sqrt(a mu / (a + mu)), a = min|W_P|^2, mu = min|W_G|^2 +
    min|W_U|^2 / sigma_min(G)^2: no controller, stable or not, can do better at that frequency."""
    ev = np.linalg.eigvals(G.A)
    w = np.concatenate([2 * np.pi * np.logspace(-3, 5, n), ev.imag[ev.imag > 0], np.abs(ev[ev.imag > 0])])

    def at(x):
        s = 1j * x
        smin = np.linalg.svd(G(s), compute_uv=False)[-1]
        a = np.min(np.abs(np.diag(WP(s)))) ** 2
        mu = np.min(np.abs(np.diag(WG(s)))) ** 2 + np.min(np.abs(np.diag(WU(s)))) ** 2 / smin**2
        return np.sqrt(a * mu / (a + mu))

    vals = np.array([at(x) for x in w])
    i = int(np.argmax(vals))
    best = vals[i]
    for x in np.geomspace(w[i] / 1.01, w[i] * 1.01, 400):
        best = max(best, at(x))
    return best


def sampled_norm(d, n=2500):
    """Weighted norm of the loop as it runs: the plant sampled by ZOH (scipy's expm), the dumped
    discrete controller, the continuous weights at the true frequency, up to Nyquist."""
    import scipy.linalg as sl

    G = ss(d["plant"])
    T = d["discrete"]["step_s"]
    k = d["discrete"]["ss"]
    Ka, Kb, Kc, Kd = (mat(k[x]) for x in "abcd")
    nx, m = G.B.shape
    M = np.zeros((nx + m, nx + m))
    M[:nx, :nx], M[:nx, nx:] = G.A * T, G.B * T
    E = sl.expm(M)
    Ad, Bd = E[:nx, :nx], E[:nx, nx:]
    WP, WU, WG = (diag(d["weights"][x]) for x in ("w_p", "w_u", "w_g"))
    p = G.noutputs

    def ev(A, B, C, D, z):
        return C @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B) + D

    def sig(x):
        z = np.exp(1j * x * T)
        g, kk = ev(Ad, Bd, G.C, G.D, z), ev(Ka, Kb, Kc, Kd, z)
        S = np.linalg.inv(np.eye(p) + g @ kk)
        Mz = np.vstack([WP(1j * x) @ S, WU(1j * x) @ kk @ S, WG(1j * x) @ (g @ kk @ S)])
        return np.linalg.svd(Mz, compute_uv=False)[0]

    w = np.geomspace(2 * np.pi * 1e-2, np.pi / T, n)
    vals = np.array([sig(x) for x in w])
    i = int(np.argmax(vals))
    best = vals[i]
    for x in np.geomspace(w[max(i - 1, 0)], w[min(i + 1, n - 1)], 200):
        best = max(best, sig(x))
    return best
