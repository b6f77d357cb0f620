"""The doublet-lattice method of `dwt` against PanelAero (the DLR DLM, installed from PyPI), live,
on the very same boxes: `dwt aero-coefficients CASE --boxes` prints our CL, CM and the box corners,
PanelAero's VLM + DLM run on those corners, and the rigid pitch/plunge coefficients must agree
within 0.5 % on three configurations (rectangular; swept and tapered; nonplanar with dihedral and
a tail above the wing), two Mach numbers, both kernels
(parabolic: PanelAero's default; quartic) and three reduced frequencies. A half-span model with
our symmetry flag is compared with PanelAero on the full-span mesh (PanelAero's own xz_symmetry
option is wrong for its DLM, docs/references.md)."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from aero_common import panelaero_grid, panelaero_qjj, rigid_coefficients  # noqa: E402

pytest.importorskip("panelaero")

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DWT = os.environ.get("DWT_BIN", os.path.join(ROOT, "target", "release", "dwt"))

K_LIST = [0.0, 0.1, 0.5]  # k = omega b / V; PanelAero's k = omega / V = k / b
TOL = 5e-3


def surface(root_le, root_chord, tip_chord, span, tip_le_offset, n_chord, n_span, dihedral_deg=0.0, spacing="uniform"):
    return (
        "[[aero.surfaces]]\n"
        f"root_le_m = [{root_le[0]}, {root_le[1]}, {root_le[2]}]\n"
        f"root_chord_m = {root_chord}\ntip_chord_m = {tip_chord}\nspan_m = {span}\n"
        f"tip_le_offset_m = {tip_le_offset}\nn_chord = {n_chord}\nn_span = {n_span}\n"
        f"dihedral_deg = {dihedral_deg}\nspan_spacing = \"{spacing}\"\nchord_spacing = \"{spacing}\"\n"
    )


PLANFORMS = {
    # docs/references.md: AR 4, c = 1, full span, 20 x 10 boxes
    "rectangle-ar4": dict(
        c_ref=1.0,
        x_ref=0.25,
        surfaces=[surface((0.0, -2.0, 0.0), 1.0, 1.0, 4.0, 0.0, 10, 20)],
    ),
    # swept (LE 30 deg) and tapered (0.5), full span as two surfaces meeting at y = 0
    "swept-tapered": dict(
        c_ref=1.5,
        x_ref=0.6,
        surfaces=[
            surface((3.0 * np.tan(np.radians(30.0)), -3.0, 0.0), 1.0, 2.0, 3.0, -3.0 * np.tan(np.radians(30.0)), 8, 10),
            surface((0.0, 0.0, 0.0), 2.0, 1.0, 3.0, 3.0 * np.tan(np.radians(30.0)), 8, 10),
        ],
    ),
    # the same wing with cosine box spacing (span and chord)
    "swept-tapered-cosine": dict(
        c_ref=1.5,
        x_ref=0.6,
        surfaces=[
            surface(
                (3.0 * np.tan(np.radians(30.0)), -3.0, 0.0), 1.0, 2.0, 3.0, -3.0 * np.tan(np.radians(30.0)), 8, 10, spacing="cosine"
            ),
            surface((0.0, 0.0, 0.0), 2.0, 1.0, 3.0, 3.0 * np.tan(np.radians(30.0)), 8, 10, spacing="cosine"),
        ],
    ),
    # nonplanar: flat left wing, right wing with 10 deg dihedral, a tail 0.3 above the wing
    # plane (the nonplanar kernel D2 and a kinked surface junction)
    "nonplanar-wing-tail": dict(
        c_ref=1.0,
        x_ref=0.25,
        surfaces=[
            surface((0.0, -3.0, 0.0), 1.0, 1.0, 3.0, 0.0, 6, 10),
            surface((0.0, 0.0, 0.0), 1.0, 1.0, 3.0, 0.0, 6, 10, dihedral_deg=10.0),
            surface((3.0, -1.0, 0.3), 0.6, 0.6, 2.0, 0.0, 4, 6),
        ],
    ),
}


def write_case(tmp_path, name, planform, mach, kernel, symmetry="none", surfaces=None):
    p = PLANFORMS[planform]
    text = (
        f'[case]\nname = "{name}"\n\n[structure]\nmodal_model = "paper-plate"\n\n[[exciters]]\nnode = 1\n\n'
        f'[aero]\nkernel = "{kernel}"\nsymmetry = "{symmetry}"\nreference_chord_m = {p["c_ref"]}\n'
        f"mach = [{mach}]\nreduced_frequencies = [{', '.join(str(k) for k in K_LIST)}]\n\n"
        + "\n".join(surfaces or p["surfaces"])
    )
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return str(path)


def run_dwt(case, x_ref):
    out = subprocess.run(
        [DWT, "aero-coefficients", case, "--boxes", "--x-ref", str(x_ref)],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout)


def rel(a, b):
    return abs(complex(*a) - b) / abs(b)


@pytest.mark.parametrize("planform", sorted(PLANFORMS))
@pytest.mark.parametrize("mach", [0.5, 0.8])
@pytest.mark.parametrize("kernel", ["parabolic", "quartic"])
def test_cl_cm_match_panelaero(tmp_path, planform, mach, kernel):
    p = PLANFORMS[planform]
    ours = run_dwt(write_case(tmp_path, "pa", planform, mach, kernel), p["x_ref"])
    b = ours["b_ref_m"]
    grid = panelaero_grid(ours["corners"])
    assert grid["n"] == ours["n_boxes"]
    for c in ours["coefficients"]:
        kv = c["k"] / b
        qjj = panelaero_qjj(grid, mach, kv, kernel)
        theirs = rigid_coefficients(grid, qjj, kv, p["x_ref"], b)
        for key in ("cl_pitch", "cm_pitch", "cl_plunge", "cm_plunge"):
            if c["k"] == 0.0 and key.endswith("plunge"):
                continue  # no force from a steady plunge
            err = rel(c[key], theirs[key])
            print(f"{planform} M {mach} {kernel} k {c['k']}: {key} dwt {complex(*c[key]):.5f} PanelAero {theirs[key]:.5f} ({100 * err:.3f} %)")
            assert err < TOL, (key, c[key], theirs[key])


def test_design_reference_numbers_reproduced_by_panelaero(tmp_path):
    """docs/references.md (PanelAero, parabolic): CLa 4.0444; k 0.1: 3.9551 + 0.3577i; k 0.5: 3.5004 + 2.5469i."""
    ours = run_dwt(write_case(tmp_path, "ref", "rectangle-ar4", 0.5, "parabolic"), 0.25)
    want = {0.0: 4.0444, 0.1: 3.9551 + 0.3577j, 0.5: 3.5004 + 2.5469j}
    for c in ours["coefficients"]:
        assert rel(c["cl_pitch"], want[c["k"]]) < 1e-4


@pytest.mark.parametrize("kernel", ["parabolic", "quartic"])
def test_half_span_symmetry_matches_panelaero_full_span(tmp_path, kernel):
    """Our half-span model with symmetry = "symmetric" against PanelAero on the mirrored full mesh."""
    half = [surface((0.0, 0.0, 0.0), 2.0, 1.0, 3.0, 3.0 * np.tan(np.radians(30.0)), 8, 10)]
    case = write_case(tmp_path, "half", "swept-tapered", 0.8, kernel, "symmetric", surfaces=half)
    ours = run_dwt(case, 0.6)
    b = ours["b_ref_m"]
    corners = ours["corners"]
    # mirror every box to y < 0, re-ordered left to right (4 <-> 1, 3 <-> 2)
    mirror = [[[c[i][0], -c[i][1], c[i][2]] for i in (3, 2, 1, 0)] for c in corners]
    grid = panelaero_grid(mirror + corners)
    for c in ours["coefficients"]:
        kv = c["k"] / b
        theirs = rigid_coefficients(grid, panelaero_qjj(grid, 0.8, kv, kernel), kv, 0.6, b)
        for key in ("cl_pitch", "cm_pitch"):
            err = rel(c[key], theirs[key])
            print(f"half-span M 0.8 {kernel} k {c['k']}: {key} dwt {complex(*c[key]):.5f} PanelAero full span {theirs[key]:.5f} ({100 * err:.4f} %)")
            assert err < TOL
