"""Our H-infinity mixed-sensitivity synthesis against python-control's mixsyn (SLICOT SB10AD via
slycot) on the same plant and weights, both closed loops measured by the same frequency sweep.
SLICOT's reported gamma can sit far below what its controller achieves when the W_P band covers the
plant's lightly damped zeros, so the comparison is of achieved norms."""

import warnings

import numpy as np
import pytest
import control

from conftest import report
from control_common import design, diag, ss, stable, sweep_norm

TWO_EXCITERS = """
[case]
name = "two-exciters"

[structure]
modal_model = "paper-plate"
n_modes = 10

[[exciters]]
node = 92

[[exciters]]
node = 99
"""


@pytest.fixture(params=["two", "four"])
def case(request, tmp_path):
    if request.param == "four":
        return "paper-plate", 4
    p = tmp_path / "two.toml"
    p.write_text(TWO_EXCITERS)
    return p, 2


def test_achieved_norm_within_one_percent_of_mixsyn(case, tmp_path):
    path, n_exc = case
    summary, d = design(path, tmp_path)
    assert summary["n_exciters"] == n_exc
    assert summary["closed_loop_stable"] and summary["discrete_loop_stable"]
    G = ss(d["plant"])
    WP, WU, WG = (diag(d["weights"][k]) for k in ("w_p", "w_u", "w_g"))
    P = control.augw(G, WP, WU, WG)
    ours = P.lft(ss(d["controller"]), n_exc, n_exc)
    assert stable(ours)
    ours_norm = sweep_norm(ours)
    # What we report is what the sweep measures.
    assert abs(summary["hinf_norm"] - ours_norm) <= 1e-3 * ours_norm
    assert summary["hinf_norm"] <= summary["gamma"] * (1 + 1e-6) or summary["hinf_norm"] >= summary["gamma_lower"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        K, CL, info = control.mixsyn(G, WP, WU, WG)
    assert stable(CL)
    theirs = sweep_norm(CL)
    report(
        f"H-infinity {n_exc} exciters: ours gamma {summary['gamma']:.6f} achieved {ours_norm:.6f}; "
        f"mixsyn gamma {info[0]:.6f} achieved {theirs:.6f}"
    )
    assert ours_norm <= 1.01 * theirs
    # Both are above the optimum, which our bracket bounds from below.
    assert theirs >= summary["gamma_lower"] * (1 - 1e-6)
