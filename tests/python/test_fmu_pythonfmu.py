"""ModalPlate.fmu, a structure FMU written in Python with pythonfmu (examples/python/modal_plate), built
from a family's modal_points.json and driven through fmpy (issue 12).

* Build: `build_modal_plate.build` packs the json as resources/modal_points.json; fmpy's validate_fmu
  finds no problem, and the model description declares that no output depends directly on an input.
* The plate alone against numpy, from the json's M, C, K, Phi only (never the FMU's code):
  - a constant force held until every free oscillation has decayed below 1e-9 (damping present) gives
    the static deflection Phi K^-1 Phi^T f (np.linalg.solve) within 1e-6, with U' and U'' ~ 0;
  - the pluck starts at the static deflection under equal forces, largest |U| = pluck_displacement_m;
  - the free decay from it equals the exact modal solution Cy W e^{Lambda t} W^-1 x0 (np.linalg.eig,
    not the FMU's matrix exponential) within 1e-6, and the eigensystem realization algorithm run on
    the recorded point displacements finds the first mode at the frequency of eig(K, M);
  - a communication step that is not a whole multiple of step_s is refused, the state untouched.
  A 3-mode, 2-point toy with coupled, not mass-normalised M, C, K runs these checks without any
  family; the families' modal_points.json run them when DWT_FMU_DIR holds the families.
* Coupled to the family's DwtAero.fmu by ideal force actuation (couple_plate_aero.py): the flutter
  speed found from the growth rate of the time response is within 1 % of family.json's
  ideal_loop_flutter_speed_m_s, which the Rust side computes from the eigenvalues of its linear loop
  for the same modes and points. The bracket starts around the p-k reference speed, not that number.
  2 s per run, growth rate after 0.3 s, regula falsi to 0.2 % of the bracket, h = step_s. That number is the
  continuous-time limit; the sampled loop converges to it as h halves (Richardson, within 0.1 %).

The report lists the speeds, their error, and the CPU cost per communication step of the plate alone
and of the coupled loop (pythonfmu's per-call overhead).
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu
from fmpy import read_model_description

from conftest import report
from fmu_family import FAMILY_CASES, family_dir, family_info

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "python"
sys.path.insert(0, str(EXAMPLES))

import build_modal_plate  # noqa: E402
import couple_plate_aero as couple  # noqa: E402

KINDS = couple.KINDS
PLUCK_M = 1e-3
SOURCES = ["toy"] + FAMILY_CASES


def toy_points() -> dict:
    """3 modes at 2 points, coupled SPD mass, damping and stiffness (not mass-normalised)."""
    rng = np.random.default_rng(12)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    w = 2 * np.pi * np.array([7.0, 19.0, 41.0])
    M = np.diag([0.7, 1.1, 0.4]) + 0.05 * np.ones((3, 3))
    L = np.linalg.cholesky(M)
    K = L @ Q @ np.diag(w**2) @ Q.T @ L.T  # SPD, coupled, eig(K, M) = w^2
    C = 0.015 * M + 2e-4 * K + 0.02 * np.outer([1.0, -0.5, 0.3], [1.0, -0.5, 0.3])  # not proportional
    phi = np.array([[1.0, 0.7, -0.4], [0.8, -0.9, 0.5]])
    return {"format": "dwt-modal-points/1", "case": "toy", "points": [11, 23], "n_modes": 3,
            "mass": M.tolist(), "damping": C.tolist(), "stiffness": K.tolist(),
            "phi_points": phi.tolist(), "step_s": 1e-4}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """built(source) -> (ModalPlate.fmu path, the modal_points dict it was built from), built once."""
    cache = {}

    def get(source: str):
        if source not in cache:
            d = tmp_path_factory.mktemp(f"plate-{source}")
            if source == "toy":
                src = d / "toy_points.json"
                src.write_text(json.dumps(toy_points()))
            else:
                src = family_dir(source) / "modal_points.json"
            data = json.loads(src.read_text())
            cache[source] = (build_modal_plate.build(src, d / "out"), data)
        return cache[source]

    return get


@pytest.fixture
def plate(built):
    """plate(source) -> (started Slave, modal_points dict); freed after the test."""
    made = []

    def make(source: str, pluck_m: float = 0.0):
        path, data = built(source)
        s = couple.Slave(path, "plate")
        made.append(s)
        s.start({"pluck_displacement_m": pluck_m})
        return s, data

    yield make
    for s in made:
        s.free()


class Model:
    """The json's structure rebuilt here: x = [q; q'], x' = A x + B f, [U; U'; U''] = Cy x + Dy f."""

    def __init__(self, data: dict):
        self.M, self.C, self.K = (np.array(data[k], dtype=float) for k in ("mass", "damping", "stiffness"))
        self.phi = np.array(data["phi_points"], dtype=float)
        self.step = float(data["step_s"])
        n = self.n = self.M.shape[0]
        self.j = self.phi.shape[0]
        Minv = np.linalg.inv(self.M)
        self.A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ self.K, -Minv @ self.C]])
        self.Cy = np.vstack([np.hstack([self.phi, 0 * self.phi]), np.hstack([0 * self.phi, self.phi]),
                             self.phi @ self.A[n:]])
        self.lam, self.W = np.linalg.eig(self.A)

    def natural_hz(self) -> np.ndarray:
        """Undamped natural frequencies, from the generalised eigenvalues of (K, M)."""
        return np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(self.M, self.K)).real)) / (2 * np.pi)

    def slowest_decay(self) -> float:
        return float(np.min(-self.lam.real))

    def pluck_state(self, pluck_m: float) -> np.ndarray:
        q = np.linalg.solve(self.K, self.phi.T @ np.ones(self.j))
        return np.concatenate([q * pluck_m / np.max(np.abs(self.phi @ q)), np.zeros(self.n)])

    def free_response(self, x0: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Exact outputs (rows t) of the unforced structure from x0, by modal superposition."""
        c = np.linalg.solve(self.W, x0)
        return ((self.Cy @ self.W) @ (np.exp(np.outer(self.lam, t)) * c[:, None])).real.T


def outputs(s: couple.Slave, j: int) -> list[int]:
    return [vr for kind in KINDS for vr in s.vrs(kind, j)]


def era_poles(y: np.ndarray, h: float, order: int, rel_sv: float = 1e-13) -> np.ndarray:
    """Continuous poles of a free response y[k] = C A^k x0 (rows k, one column per channel) by the
    eigensystem realization algorithm (Juang & Pappa 1985): SVD of the block Hankel matrix of the
    samples, realised state matrix from the shifted Hankel matrix, log of its eigenvalues over h.
    order: the number of states. The realisation keeps every singular value above rounding (rel_sv),
    up to order: weakly plucked modes sit near 1e-10 of the largest, and dropping them moves the others."""
    rows = max(24, order // y.shape[1] + 4)
    cols = y.shape[0] - rows - 1
    H0 = np.vstack([y[i : i + cols].T for i in range(rows)])
    H1 = np.vstack([y[i + 1 : i + 1 + cols].T for i in range(rows)])
    U, S, Vt = np.linalg.svd(H0, full_matrices=False)
    r = min(order, int(np.sum(S > rel_sv * S[0])))
    w = 1 / np.sqrt(S[:r])
    Ar = (w[:, None] * U[:, :r].T) @ H1 @ (Vt[:r].T * w[None, :])
    return np.log(np.linalg.eigvals(Ar).astype(complex)) / h


# ---- build --------------------------------------------------------------------------------------


@pytest.mark.parametrize("source", SOURCES)
def test_built_fmu_is_valid_and_declares_no_feedthrough(source, built):
    path, data = built(source)
    problems = validate_fmu(str(path))
    assert problems == [], f"fmpy.validate_fmu on {path}: {problems}"
    md = read_model_description(str(path))
    j = len(data["phi_points"])
    names = {v.name: v for v in md.modelVariables}
    expected = [f"point_force[{i + 1}]" for i in range(j)] + [f"{k}[{i + 1}]" for k in KINDS for i in range(j)]
    missing = [n for n in expected + ["pluck_displacement_m"] if n not in names]
    assert not missing, f"{path} lacks {missing}"
    assert [v.name for v in md.modelVariables if v.causality == "input"] == expected[:j]
    # dependencies="" (no input reaches an output within a step), not pythonfmu's default (all inputs)
    deps = {u.variable.name: u.dependencies for u in md.outputs}
    assert set(deps) == set(expected[j:]) and all(d == [] for d in deps.values()), deps


# ---- the plate alone ----------------------------------------------------------------------------


@pytest.mark.parametrize("source", SOURCES)
def test_held_force_settles_at_static_deflection(source, plate):
    s, data = plate(source)
    m = Model(data)
    sigma = m.slowest_decay()
    assert sigma > 0, f"{source}: an undamped or unstable mode (min -Re lambda = {sigma}); the plate cannot settle"
    f = np.array([1.0, -0.6, 1.7, 0.4, -1.2, 0.9, 2.0, -0.3][: m.j] * (m.j // 8 + 1))[: m.j]
    u_static = m.phi @ np.linalg.solve(m.K, m.phi.T @ f)
    a_first = m.phi @ np.linalg.solve(m.M, m.phi.T @ f)  # acceleration right after the force is applied
    # 1000 internal steps per doStep (the N-step map); long enough for the slowest mode to fall to 1e-9
    H = 1000 * m.step
    n = math.ceil(math.log(1e9) / sigma / H)
    s.fmu.setReal(s.vrs("point_force", m.j), f.tolist())
    for k in range(n):
        s.fmu.doStep(k * H, H)
    y = np.array(s.fmu.getReal(outputs(s, m.j)))
    U, V, A = y[: m.j], y[m.j : 2 * m.j], y[2 * m.j :]
    err = np.linalg.norm(U - u_static) / np.linalg.norm(u_static)
    report(f"ModalPlate {source}: static deflection after {n * H:.1f} s of held force, relative error {err:.1e}")
    assert err <= 1e-6, f"{source}: U = {U}, Phi K^-1 Phi^T f = {u_static} (relative error {err:.2e})"
    w1 = 2 * np.pi * m.natural_hz()[0]
    assert np.linalg.norm(V) <= 1e-6 * w1 * np.linalg.norm(u_static), f"{source}: U' = {V} has not settled"
    # U'' uses the held force: without it U'' would be -Phi M^-1 K q, of the order of a_first
    assert np.linalg.norm(A) <= 1e-6 * np.linalg.norm(a_first), f"{source}: U'' = {A} at rest (force held {f})"


@pytest.mark.parametrize("source", SOURCES)
def test_free_decay_from_pluck(source, plate):
    s, data = plate(source, pluck_m=PLUCK_M)
    m = Model(data)
    x0 = m.pluck_state(PLUCK_M)
    outs = outputs(s, m.j)
    y0 = np.array(s.fmu.getReal(outs))
    assert np.max(np.abs(y0[: m.j])) == pytest.approx(PLUCK_M, rel=1e-12), f"{source}: U(0) = {y0[: m.j]}"
    np.testing.assert_allclose(y0, m.Cy @ x0, rtol=0, atol=1e-9 * np.max(np.abs(m.Cy @ x0)),
                               err_msg=f"{source}: outputs at t = 0 are not the pluck's")

    # one internal step per doStep, as in the coupled loop: this also measures pythonfmu's overhead
    h, n = m.step, 20000
    y = np.empty((n + 1, 3 * m.j))
    get, step = s.fmu.getReal, s.fmu.doStep
    t0 = time.process_time()
    for k in range(n):
        y[k] = get(outs)
        step(k * h, h)
    cpu_us = 1e6 * (time.process_time() - t0) / n
    y[n] = get(outs)
    ref = m.free_response(x0, np.arange(n + 1) * h)
    for b, kind in enumerate(KINDS):
        sl = slice(b * m.j, (b + 1) * m.j)
        scale = np.max(np.abs(ref[:, sl]))
        err = np.max(np.abs(y[:, sl] - ref[:, sl])) / scale
        assert err <= 1e-6, f"{source}: {kind} off the exact free decay by {err:.2e} of its largest value"

    # first mode: ERA on the point displacements decimated to ~20 samples per period of the highest mode
    f_nat = m.natural_hz()
    dec = max(1, int(1 / (20 * f_nat[-1] * h)))
    poles = era_poles(y[::dec, : m.j], dec * h, 2 * m.n)
    found = np.min(np.abs(poles[poles.imag > 0])) / (2 * np.pi)  # natural frequency |lambda| / 2 pi
    lam1 = m.lam[m.lam.imag > 0][np.argmin(np.abs(m.lam[m.lam.imag > 0]))]
    near = poles[np.argmin(np.abs(poles - lam1))]
    report(f"ModalPlate {source}: first mode from the free decay {found:.6f} Hz, eig(K, M) {f_nat[0]:.6f} Hz "
           f"(rel. {found / f_nat[0] - 1:+.1e}); plate alone {cpu_us:.1f} us CPU per get + doStep")
    # the pole itself (damped) to rounding; its modulus to eig(K, M) up to the damping coupling (tiny)
    assert abs(near - lam1) <= 1e-6 * abs(lam1), f"{source}: ERA pole {near}, eigenvalue of A {lam1}"
    assert found == pytest.approx(f_nat[0], rel=1e-4), f"{source}: first mode {found} Hz, eig(K, M) {f_nat[0]} Hz"


def test_refuses_a_step_that_is_not_a_whole_multiple(plate):
    s, data = plate("toy", pluck_m=PLUCK_M)
    j, h = len(data["phi_points"]), data["step_s"]
    outs = outputs(s, j)
    s.fmu.doStep(0.0, 3 * h)
    before = s.fmu.getReal(outs)
    with pytest.raises(FMICallException) as e:
        s.fmu.doStep(3 * h, 1.5 * h)
    assert e.value.status >= 2, f"status {e.value.status}"  # pythonfmu maps do_step False to fmi2Discard
    assert s.fmu.getReal(outs) == before, "a refused step changed the outputs"
    s.fmu.doStep(3 * h, 2 * h)  # a whole multiple goes on from where it was
    assert s.fmu.getReal(outs) != before


def test_outputs_do_not_feel_the_force_being_set(plate):
    """The force set at t_k acts over the coming step only: U'' at t_k keeps the force held before."""
    s, data = plate("toy", pluck_m=PLUCK_M)
    j, h = len(data["phi_points"]), data["step_s"]
    outs = outputs(s, j)
    s.fmu.doStep(0.0, h)
    before = s.fmu.getReal(outs)
    s.fmu.setReal(s.vrs("point_force", j), [5.0] * j)
    assert s.fmu.getReal(outs) == before, "setting point_force changed the outputs before doStep"
    s.fmu.doStep(h, h)
    m = Model(data)
    a_jump = m.phi @ np.linalg.solve(m.M, m.phi.T @ np.full(j, 5.0))
    y = np.array(s.fmu.getReal(outs))
    # after the step U'' carries the held force's Phi M^-1 Phi^T f (motion terms change by O(h) only)
    jump = y[2 * j :] - np.array(before[2 * j :])
    np.testing.assert_allclose(jump, a_jump, rtol=1e-2, err_msg="U'' after a step does not include the held force")


# ---- coupled to DwtAero -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def speed(tmp_path_factory):
    """speed(case, step_s) -> couple.flutter_speed result (2 s runs, skip 0.3 s, regula falsi to 0.2 %), once."""
    cache = {}

    def get(case: str, step_s: float):
        if (case, step_s) not in cache:
            work = tmp_path_factory.mktemp(f"couple-{case}")
            cache[case, step_s] = couple.flutter_speed(family_dir(case), run_s=2.0, skip_s=0.3, rel_tol=2e-3,
                                                       step_s=step_s, workdir=work)
        return cache[case, step_s]

    return get


@pytest.mark.parametrize("case", FAMILY_CASES)
def test_flutter_speed_matches_the_rust_ideal_loop(case, speed):
    fam = family_info(case)
    res = speed(case, fam["step_s"])
    ref = fam["ideal_loop_flutter_speed_m_s"]
    err = res["speed_m_s"] / ref - 1
    report(f"ModalPlate + DwtAero {case}: flutter {res['speed_m_s']:.4f} m/s, family ideal loop {ref:.4f} m/s "
           f"({err:+.3%}); {res['runs']} runs of 2 s at h = {res['h']:g} s, {res['cpu_s']:.1f} s CPU, "
           f"{res['cpu_us_per_step']:.1f} us per coupled step")
    tried = ", ".join(f"{v:.3f}: {r:+.3f}" for v, r in res["tried"])
    assert abs(err) <= 0.01, f"{case}: {res['speed_m_s']:.4f} m/s vs {ref:.4f} m/s ({err:+.2%}); V: growth rate {tried}"


@pytest.mark.parametrize("case", FAMILY_CASES)
def test_sampled_loop_converges_to_the_ideal_loop_speed(case, speed):
    """family.json's speed comes from continuous-time eigenvalues; the loop sampled at h (force held by the
    plate, DwtAero's lag states driven by held inputs, DwtAero's one-step latency) is O(h) off the loop
    without latency. Halving h halves the sampling error and the latency (one communication step), so
    the Richardson extrapolation 2 V(h/2) - V(h) must land on the eigenvalue number of the ideal loop
    without latency (family.json's ideal_loop_flutter_speed_zero_latency_m_s), far tighter than the 1 %
    of the test above."""
    fam = family_info(case)
    h = fam["step_s"]
    v1, v2 = speed(case, h)["speed_m_s"], speed(case, h / 2)["speed_m_s"]
    ref = fam["ideal_loop_flutter_speed_zero_latency_m_s"]
    v0 = 2 * v2 - v1
    report(f"ModalPlate + DwtAero {case}: flutter at h = {h:g} s {v1 / ref - 1:+.3%}, at h/2 {v2 / ref - 1:+.3%}, "
           f"extrapolated to h = 0 {v0:.4f} m/s ({v0 / ref - 1:+.3%}) vs the family's {ref:.4f} m/s")
    assert abs(v0 / ref - 1) <= 1e-3, (
        f"{case}: V(h) = {v1:.4f}, V(h/2) = {v2:.4f}, extrapolated {v0:.4f} m/s vs {ref:.4f} m/s ({v0 / ref - 1:+.3%})")
