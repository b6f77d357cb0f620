"""Shared helpers of the aero Python tests and the AIC benchmark: PanelAero aerogrids built from
box corners (ours, or a plain rectangle), and rigid pitch/plunge coefficients from PanelAero."""
import copy

import numpy as np


def panelaero_grid(corners):
    """PanelAero aerogrid dict from boxes given as 4 corners each (1 inboard LE, 2 inboard TE,
    3 outboard TE, 4 outboard LE), with PanelAero's own point definitions."""
    keys = ("l", "A", "N", "offset_l", "offset_k", "offset_j", "offset_P1", "offset_P3")
    g = {k: [] for k in keys}
    for c in corners:
        c1, c2, c3, c4 = (np.asarray(p, dtype=float) for p in c)
        l1, l2, b1, b2 = c2 - c1, c3 - c4, c4 - c1, c3 - c2
        lm, bm = (l1 + l2) / 2.0, (b1 + b2) / 2.0
        g["l"].append(lm[0])
        g["A"].append(np.linalg.norm(np.cross(lm, bm)))
        g["N"].append(np.cross(l1, b1) / np.linalg.norm(np.cross(l1, b1)))
        g["offset_l"].append(c1 + 0.25 * lm + 0.5 * b1)
        g["offset_k"].append(c1 + 0.50 * lm + 0.5 * b1)
        g["offset_j"].append(c1 + 0.75 * lm + 0.5 * b1)
        g["offset_P1"].append(c1 + 0.25 * l1)
        g["offset_P3"].append(c4 + 0.25 * l2)
    out = {k: np.array(v) for k, v in g.items()}
    out["n"] = len(corners)
    return out


def panelaero_grid_rectangle(chord, span, n_span, n_chord):
    """Full-span flat rectangle centred on y = 0."""
    corners = []
    ys = np.linspace(-span / 2.0, span / 2.0, n_span + 1)
    xs = np.linspace(0.0, chord, n_chord + 1)
    for i in range(n_span):
        for j in range(n_chord):
            corners.append([[xs[j], ys[i], 0.0], [xs[j + 1], ys[i], 0.0], [xs[j + 1], ys[i + 1], 0.0], [xs[j], ys[i + 1], 0.0]])
    return panelaero_grid(corners)


def panelaero_qjj(grid, mach, k_omega_v, method):
    from panelaero import DLM, VLM

    ajj, _ = VLM.calc_Ajj(aerogrid=copy.deepcopy(grid), Ma=mach)
    if k_omega_v > 0.0:
        ajj = ajj + DLM.calc_Ajj(aerogrid=copy.deepcopy(grid), Ma=mach, k=k_omega_v, method=method)
    return -np.linalg.inv(ajj)


def rigid_coefficients(grid, qjj, k_omega_v, x_ref, b_ref):
    """CL, CM (nose up, about x_ref, per unit alpha) of pitch and of plunge (per unit h/b),
    forces at the 1/4-chord load points, S = sum of box areas, c_ref = 2 b_ref."""
    x = grid["offset_j"][:, 0]
    nz = grid["N"][:, 2]
    w_pitch = nz * (1.0 + 1j * k_omega_v * (x - x_ref))
    w_plunge = -1j * k_omega_v * b_ref * nz
    s = grid["A"].sum()
    out = {}
    for name, w in (("pitch", w_pitch), ("plunge", w_plunge)):
        cp = qjj @ w
        f = cp * grid["A"] * nz
        out["cl_" + name] = f.sum() / s
        out["cm_" + name] = -(f * (grid["offset_l"][:, 0] - x_ref)).sum() / (s * 2.0 * b_ref)
    return out
