"""Our H-infinity mixed-sensitivity synthesis held against references that can fail:

- the provable pointwise lower bound max_w sqrt(a mu / (a + mu)) computed here from the plant's
  frequency response (no controller beats it): our optimum must be within 0.1 % of it;
- SLICOT's SB10AD (slycot) with gtol = 1e-2, which gives a sound controller: its achieved norm must
  lie between ours (it cannot beat our near-optimum by more than rounding) and its own gamma
  (python-control's mixsyn calls SB10AD with gtol = 0, whose controller is numerically broken here:
  gamma 0.10045 below the bound, loop peaking at DC with 0.288 / 3.03);
- the sampled loop (ZOH plant by scipy, our dumped discrete controller) within 5 % of the
  continuous norm, and equal to what we report."""

import warnings

import numpy as np
import pytest
import control
from slycot import sb10ad

from conftest import report
from control_common import design, diag, lower_bound, sampled_norm, ss, stable, sweep_norm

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


@pytest.fixture(params=["two", "four", "experimental"])
def case(request, tmp_path):
    if request.param == "four":
        return "paper-plate", 4
    if request.param == "experimental":
        return "experimental-plate", 2
    p = tmp_path / "two.toml"
    p.write_text(TWO_EXCITERS)
    return p, 2


# SB10AD with gtol 1e-2 is sound on the paper plate; on the experimental plate it returns gamma
# 0.143 below the provable bound 0.548 with a loop reaching 2.6, so it is no reference there.
SLICOT_SOUND = {"paper-plate", "two.toml"}


def problem(d):
    G = ss(d["plant"])
    WP, WU, WG = (diag(d["weights"][k]) for k in ("w_p", "w_u", "w_g"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        P = control.augw(G, WP, WU, WG)
    return G, WP, WU, WG, P


def test_optimum_within_a_tenth_of_a_percent_of_the_lower_bound(case, tmp_path):
    path, n_exc = case
    # sampled_norm_tol large: no back-off, the γ-iteration's optimum itself.
    summary, d = design(path, tmp_path, ["--set", "control.sampled_norm_tol=100"])
    assert summary["n_exciters"] == n_exc and summary["closed_loop_stable"]
    G, WP, WU, WG, P = problem(d)
    bound = lower_bound(G, WP, WU, WG)
    cl = P.lft(ss(d["controller"]), n_exc, n_exc)
    assert stable(cl)
    ours = sweep_norm(cl)
    report(f"H-infinity {path}: bound {bound:.6f}, ours gamma {summary['gamma']:.6f} achieved {ours:.6f}")
    # What we report is what the sweep measures, and the bound we report is the one computed here.
    assert abs(summary["hinf_norm"] - ours) <= 1e-5 * ours
    assert abs(summary["gamma_lower_bound"] - bound) <= 1e-5 * bound
    # No controller beats the bound; ours is within 0.1 % of it and meets the γ it reports.
    assert bound * (1 - 1e-9) <= ours <= 1.001 * bound
    assert bound <= summary["gamma"] and ours <= summary["gamma"] * (1 + 1e-6)

    # SLICOT with a looser tolerance: sound, so between our near-optimum and its own gamma.
    if str(path).split("/")[-1] not in SLICOT_SOUND:
        return
    n = P.A.shape[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = sb10ad(n, P.ninputs, P.noutputs, n_exc, n_exc, 1e100, P.A, P.B, P.C, P.D, gtol=1e-2)
    gam = out[0]
    slicot_cl = control.ss(*out[5:9])
    assert stable(slicot_cl)
    theirs = sweep_norm(slicot_cl)
    report(f"  SLICOT SB10AD gtol 1e-2: gamma {gam:.6f} achieved {theirs:.6f}")
    assert theirs >= ours * (1 - 1e-4)
    assert theirs <= gam * (1 + 1e-6)
    assert theirs >= bound * (1 - 1e-9)


def test_sampled_loop_within_five_percent_of_the_continuous_design(case, tmp_path):
    path, n_exc = case
    summary, d = design(path, tmp_path)
    assert summary["discrete_loop_stable"]
    G, WP, WU, WG, P = problem(d)
    cont = sweep_norm(P.lft(ss(d["controller"]), n_exc, n_exc))
    samp = sampled_norm(d)
    report(f"  {path} as run: continuous {cont:.6f}, sampled {samp:.6f} (dwt: {summary['sampled_hinf_norm']:.6f})")
    assert abs(summary["hinf_norm"] - cont) <= 1e-5 * cont
    assert abs(summary["sampled_hinf_norm"] - samp) <= 2e-3 * samp
    assert 0.95 * cont <= samp <= 1.05 * cont
    # The back-off costs at most a few per cent over the bound.
    assert cont <= 1.05 * lower_bound(G, WP, WU, WG)
