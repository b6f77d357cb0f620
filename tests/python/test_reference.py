"""The numpy reference checks itself before it judges the FMU: the direct frequency-domain solve
and the eigen (state-space) route agree, the exact ZOH-sampled response has the right limits, and
the outputs are consistent with each other in time. Also measures how far the first-order ZOH
correction H(iω)(1 − e^{−iωh})/(iωh) is from the exact sampled response (why test_rig_frf.py
uses the exact one)."""

import numpy as np
import pytest

from conftest import report
from dwt_reference import OUTPUT_KINDS

CASES = ["paper-plate", "experimental-plate"]
FREQS = [0.5, 5.0, 10.0, 20.0, 50.0, 100.0, 150.0]


def rel_err(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


@pytest.mark.parametrize("case", CASES)
def test_case_is_read_as_written(case, reference):
    r = reference(case)
    expected = {"paper-plate": (10, 4, [92, 99, 62, 69]), "experimental-plate": (8, 2, [44, 48])}[case]
    assert (r.n_modes, r.n_exciters, [e.node for e in r.exciters]) == expected
    assert r.internal_step_s == 1e-4
    assert np.all(np.diff(r.frequency_hz) > 0), "modes are kept in file order, lowest first"
    for e in r.exciters:
        assert e.params["resistance_ohm"] == 0.52 and e.params["force_constant_n_a"] == 7.30


@pytest.mark.parametrize("case", CASES)
def test_direct_solve_equals_eigen_route(case, reference):
    r = reference(case)
    for f in FREQS:
        a, b = r.frf(f), r.modal_frf(f)
        for kind in OUTPUT_KINDS:
            assert rel_err(b[kind], a[kind]) < 1e-9, (case, f, kind)


@pytest.mark.parametrize("case", CASES)
def test_sampled_frf_limits(case, reference):
    r = reference(case)
    for f in [5.0, 50.0, 100.0]:
        w = 2 * np.pi * f
        # h → 0: the sampled response tends to the continuous one times the ZOH's e^{−iωh/2} sinc.
        h = 1e-7
        zoh = (1 - np.exp(-1j * w * h)) / (1j * w * h)
        hd, hc = r.sampled_frf(f, h), r.frf(f)
        for kind in OUTPUT_KINDS:
            assert rel_err(hd[kind], hc[kind] * zoh) < 1e-6, (case, f, kind)
    # z = 1 (DC): the sampled model has the continuous DC gain exactly.
    dc_d, dc_c = r.sampled_frf(0.0, 1e-3), r.frf(0.0)
    for kind in ("point_displacement", "exciter_force", "coil_current"):
        assert rel_err(dc_d[kind], dc_c[kind]) < 1e-9


@pytest.mark.parametrize("case", CASES)
def test_dc_physics(case, reference):
    r = reference(case)
    dc = r.dc_gain()
    G = np.array([e.params["amplifier_gain"] for e in r.exciters])
    R = np.array([e.params["resistance_ohm"] for e in r.exciters])
    # No motion at DC, so no back-EMF: I = G_V V / R on the driven coil only.
    np.testing.assert_allclose(dc["coil_current"], np.diag(G / R), atol=1e-12)
    assert np.max(np.abs(dc["point_velocity"])) < 1e-12
    # Force on the structure = K_f I − k x, and the structure balances it: K̄ q = Φᵀ f.
    Kf = r.diag("force_constant_n_a")
    k = r.diag("stiffness_n_m")
    np.testing.assert_allclose(dc["exciter_force"], Kf @ dc["coil_current"] - k @ dc["point_displacement"], rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("case", CASES)
def test_step_response_is_consistent(case, reference):
    r = reference(case)
    h = 1e-5
    t = np.arange(0, 0.2, h)
    y = r.step_response(t, np.eye(r.n_exciters)[0])
    d, v, a = y["point_displacement"], y["point_velocity"], y["point_acceleration"]
    assert np.all(y["coil_current"][0] == 0) and np.all(d[0] == 0)
    np.testing.assert_allclose(np.gradient(d, h, axis=0)[1:-1], v[1:-1], atol=2e-4 * np.max(np.abs(v)))
    np.testing.assert_allclose(np.gradient(v, h, axis=0)[1:-1], a[1:-1], atol=2e-3 * np.max(np.abs(a)))
    # Long after the step: the DC gain.
    late = r.step_response(np.array([60.0 / r.slowest_decay_rate()]), np.eye(r.n_exciters)[0])
    dc = r.dc_gain()
    for kind in ("point_displacement", "exciter_force", "coil_current"):
        np.testing.assert_allclose(late[kind][0], dc[kind][:, 0], rtol=1e-9, atol=1e-12)


def test_first_order_zoh_correction_error(reference):
    """Not a check of the FMU: quantifies what the exact ZOH-sampled reference buys."""
    for case in CASES:
        r = reference(case)
        for h in (1e-4, 5e-4):
            worst = 0.0
            for f in (5.0, 10.0, 20.0, 50.0, 100.0):
                w = 2 * np.pi * f
                approx = r.frf(f)["exciter_force"] * (1 - np.exp(-1j * w * h)) / (1j * w * h)
                exact = r.sampled_frf(f, h)["exciter_force"]
                # relative to the largest force at that frequency (cross terms can be small)
                worst = max(worst, np.max(np.abs(approx - exact)) / np.max(np.abs(exact)))
            report(f"reference {case}: first-order ZOH correction vs exact sampled FRF, h = {h:g} s: max error {worst:.2e} (of the largest force)")
            # A fair approximation, not a free one: at h = 5e-4 s it is off by about 1 % of the
            # largest force, the whole budget of the Fig. 16 check.
            assert 1e-6 < worst < 5e-2
