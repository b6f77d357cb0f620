"""DwtRig + DwtAero + DwtController wired by examples/python/dwt_master.py against DwtLoop (issues 12, 20).

a. At h = step_s and below flutter, the three FMUs in the master's Jacobi scheme (FMI 2.0: outputs read
   only after doStep) reproduce DwtLoop's outputs to 1e-9 RMS: DwtAero and DwtController publish one
   step late, as DwtLoop's computer does by default. Both cases. The master never reads an output after
   setting an input without a doStep between (FMI 2.0 §4.2.4), recorded on every FMU2Slave call.
b. The flutter speed, found from each system's own point displacements (zero of the growth rate of the
   log-RMS envelope), moves with a 1 ms aero -> controller delay as DwtLoop's does with delay_s, and
   as family.json's delay_study (eigenvalues, Pade delay) predicts. Both cases, ~15 s of CPU.
c. The one-step latency moves DwtLoop's flutter speed (computational_latency true / false) as the
   eigenvalue loop predicts (family.json, with and without the latency). Both cases.
d. A velocity ramp put on DwtLoop's flow_velocity input by the master shows its onset (the minimum of
   the displacement envelope) near the eigenvalue speed within the bias a ramp implies, and where
   `dwt loop --method time --ramp-rate` (zero latency, its own controller) finds it within what the
   latency moves. paper-plate (the case `dwt loop` runs here).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import dwt_reference as ref
from conftest import report
from fmu_family import FAMILY_CASES, family_dir, family_info

sys.path.insert(0, str(ref.REPO_ROOT / "examples" / "python"))
import couple_plate_aero as couple  # noqa: E402  (its Illinois regula falsi)
import dwt_master  # noqa: E402
from dwt_master import Master, rel_rms_error  # noqa: E402

CASE = "paper-plate"
KINDS = ("point_displacement", "force_reference", "amplifier_voltage", "exciter_force")
RUN_S = 2.0  # test a, and each run of the flutter search
SKIP_S = 0.3  # the pluck's fast transients, left out of the growth-rate fit
DELAY_S = 1e-3
RAMP_RATE = 5.0  # m/s^2


def names(j: int, kinds=KINDS) -> list[str]:
    return [f"{k}[{i}]" for k in kinds for i in range(1, j + 1)]


@pytest.fixture(scope="module")
def fam() -> dict:
    return family_info(CASE)


@pytest.fixture(scope="module")
def loop1(tmp_path_factory):
    with Master(family_dir(CASE), loop=True, unzip_root=tmp_path_factory.mktemp("loop1")) as m:
        yield m


# ---- a. the wired FMUs are DwtLoop -----------------------------------------------------------------


@pytest.mark.parametrize("case", FAMILY_CASES)
def test_three_fmus_reproduce_dwtloop(case, tmp_path):
    fam = family_info(case)
    j = len(fam["points"])
    v = 0.95 * fam["controlled_loop_flutter_speed_m_s"]
    outs = names(j)
    with Master(family_dir(case), unzip_root=tmp_path / "3") as loop3, \
         Master(family_dir(case), loop=True, unzip_root=tmp_path / "1") as loop1:
        r3 = loop3.run(v, RUN_S, outs)
        r1 = loop1.run(v, RUN_S, outs)
    assert r3.y.shape == r1.y.shape == (int(round(RUN_S / fam["step_s"])), len(outs))
    # the comparison means something only if the loop moves: the pluck must still be visible at the end
    late = r1.kind("point_displacement")[-int(0.2 / fam["step_s"]):]
    assert np.sqrt(np.mean(late**2)) > 1e-9, f"{case}: DwtLoop's response died out"
    errs = {n: rel_rms_error(r3[n], r1[n]) for n in outs}
    for k in KINDS:
        worst = max((e, n) for n, e in errs.items() if n.startswith(k + "["))
        report(f"{case}: master (Jacobi) vs DwtLoop at {v:.2f} m/s, {RUN_S} s, h = {fam['step_s']}: {k} worst RMS "
               f"error {worst[0]:.2e} ({worst[1]})")
    bad = {n: e for n, e in errs.items() if not e < 1e-9}
    assert not bad, f"three FMUs differ from DwtLoop by more than 1e-9 RMS: {bad}"


def get_after_set(calls: list[tuple[str, str]]) -> list[str]:
    """Every get of an instance that follows a set of the same instance with no doStep between, once
    the instance has left initialization (FMI 2.0 §4.2.4 allows the get only after a doStep)."""
    pending, stepping, bad = {}, set(), []
    for i, (inst, call) in enumerate(calls):
        if call == "exitInitializationMode":
            stepping.add(inst)
            pending[inst] = None
        elif inst not in stepping:
            continue
        elif call.startswith("set"):
            pending[inst] = pending[inst] or f"{call} (call {i})"
        elif call == "doStep":
            pending[inst] = None
        elif call.startswith("get") and pending.get(inst):
            bad.append(f"{inst}: {call} (call {i}) after {pending[inst]} without doStep")
    return bad


def test_the_checker_sees_a_get_after_set():
    ok = [("a", "exitInitializationMode"), ("a", "getReal"), ("a", "setReal"), ("a", "doStep"), ("a", "getReal")]
    assert get_after_set(ok) == []
    bad = ok[:3] + [("b", "doStep"), ("a", "getReal")]  # another instance's step does not count
    assert len(get_after_set(bad)) == 1


@pytest.mark.parametrize("loop,scheme,ramp", [(False, "jacobi", False), (False, "jacobi", True),
                                              (False, "sequential", False), (True, "jacobi", True)])
def test_master_never_gets_after_set(loop, scheme, ramp, tmp_path, monkeypatch):
    calls = []

    recorded = ["exitInitializationMode", "doStep", "getReal", "getInteger", "getBoolean", "getString",
                "setReal", "setInteger", "setBoolean", "setString"]

    base = dwt_master.FMU2Slave

    def recording(name):
        def call(self, *a, **k):
            calls.append((self.instanceName, name))
            return getattr(base, name)(self, *a, **k)
        return call

    # fmpy picks the FMI version of its C functions from the class name: it must start with FMU2
    Recording = type("FMU2Recording", (base,), {n: recording(n) for n in recorded})
    monkeypatch.setattr(dwt_master, "FMU2Slave", Recording)
    fam = family_info(CASE)
    v0 = 0.9 * fam["controlled_loop_flutter_speed_m_s"]
    with Master(family_dir(CASE), loop=loop, unzip_root=tmp_path) as m:
        m.run((lambda t: v0 + t) if ramp else v0, 50 * fam["step_s"], ["point_displacement[1]"],
              delay_steps=2, scheme=scheme)
    steps = sum(c == "doStep" for _, c in calls)
    gets = sum(c.startswith("get") for _, c in calls)
    report(f"master loop={loop} {scheme} ramp={ramp}: {len(calls)} FMI calls ({steps} doStep, {gets} get), "
           f"{len(get_after_set(calls))} gets after a set")
    assert steps >= 49 and gets >= 49, f"the recording missed the run: {steps} doStep, {gets} get"
    assert get_after_set(calls) == []


# ---- b. the flutter speed and the delay ------------------------------------------------------------


def growth_rate(r, freq_hz: float) -> float:
    """Slope (1/s) of ln RMS of the point displacements over windows of one flutter period, after SKIP_S.
    One whole period per window, so the oscillation itself does not ripple the envelope."""
    u = r.kind("point_displacement")
    h = r.t[1] - r.t[0]
    w = max(1, int(round(1.0 / (freq_hz * h))))
    nw = len(u) // w
    ms = (u[: nw * w] ** 2).reshape(nw, w * u.shape[1]).mean(axis=1)
    tc = (np.arange(nw) + 0.5) * w * h
    keep = tc >= SKIP_S
    return float(np.polyfit(tc[keep], 0.5 * np.log(ms[keep]), 1)[0])


def zero_of(rate, v0: float, rel: float = 0.03, tol: float = 1e-4, max_runs: int = 12):
    """The velocity where rate(v) crosses zero, from a bracket v0 (1 -/+ rel), widened if needed, by the
    Illinois variant of regula falsi (the growth rate is smooth and nearly linear in v there)."""
    tried = []

    def r(v):
        tried.append((v, rate(v)))
        return tried[-1][1]

    lo, hi = v0 * (1 - rel), v0 * (1 + rel)
    r_lo, r_hi = r(lo), r(hi)
    while r_lo > 0 and len(tried) < max_runs:
        hi, r_hi, lo = lo, r_lo, lo * (1 - rel)
        r_lo = r(lo)
    while r_hi < 0 and len(tried) < max_runs:
        lo, r_lo, hi = hi, r_hi, hi * (1 + rel)
        r_hi = r(hi)
    assert r_lo < 0 < r_hi, f"no sign change of the growth rate around {v0:.2f} m/s: {tried}"
    def settled(v, v_new, lo, hi):
        return v is not None and abs(v_new - v) < tol * v_new

    v = couple.illinois(r, lo, r_lo, hi, r_hi, settled, max_runs - len(tried))
    return v, tried


def eigen_speed(fam: dict, delay_s: float) -> float:
    """delay_study's eigenvalue flutter speed at delay_s (linear between its rows if none is there)."""
    rows = sorted((r["delay_s"], r["controlled_loop_flutter_speed_m_s"]) for r in fam["delay_study"])
    if not any(abs(d) < 1e-12 for d, _ in rows):
        rows.insert(0, (0.0, fam["controlled_loop_flutter_speed_m_s"]))
    ds, vs = zip(*rows)
    if not ds[0] - 1e-12 <= delay_s <= ds[-1] + 1e-12:
        pytest.fail(f"family.json delay_study covers {ds[0]} .. {ds[-1]} s, not {delay_s} s")
    return float(np.interp(delay_s, ds, vs))


@pytest.mark.parametrize("case", FAMILY_CASES)
def test_flutter_speed_moves_with_delay(case, tmp_path):
    fam = family_info(case)
    with Master(family_dir(case), unzip_root=tmp_path / "3") as loop3, \
         Master(family_dir(case), loop=True, unzip_root=tmp_path / "1") as loop1:
        flutter_speeds_with_delay(case, fam, loop3, loop1)


def flutter_speeds_with_delay(case, fam, loop3, loop1):
    j = len(fam["points"])
    h = fam["step_s"]
    d = int(round(DELAY_S / h))
    assert abs(d * h - DELAY_S) < 1e-12, "the delay must be whole steps"
    f = fam["controlled_loop_flutter_frequency_hz"]
    disp = names(j, ["point_displacement"])
    v_eig = {0.0: eigen_speed(fam, 0.0), DELAY_S: eigen_speed(fam, DELAY_S)}

    def master_rate(steps):
        return lambda v: growth_rate(loop3.run(v, RUN_S, disp, delay_steps=steps), f)

    def loop_rate(delay_s):
        return lambda v: growth_rate(loop1.run(v, RUN_S, disp, start={"DwtLoop": {"delay_s": delay_s}}), f)

    speeds = {}
    v0 = fam["controlled_loop_flutter_speed_m_s"]
    for label, rate, delay_s in [("master", master_rate(0), 0.0), ("master", master_rate(d), DELAY_S),
                                 ("DwtLoop", loop_rate(0.0), 0.0), ("DwtLoop", loop_rate(DELAY_S), DELAY_S)]:
        v, tried = zero_of(rate, v0)
        speeds[label, delay_s] = v
        report(f"{case}: flutter speed, {label}, delay {delay_s * 1e3:g} ms: {v:.3f} m/s from {len(tried)} runs of "
               f"{RUN_S} s (eigen {v_eig[delay_s]:.3f} m/s)")

    for delay_s in (0.0, DELAY_S):
        vm, vl = speeds["master", delay_s], speeds["DwtLoop", delay_s]
        report(f"{case}: flutter speed, delay {delay_s * 1e3:g} ms: master / DwtLoop - 1 = {vm / vl - 1:+.2e}")
        assert abs(vm / vl - 1) < 5e-3, (
            f"delay {delay_s} s: master flutter speed {vm:.3f} m/s vs DwtLoop {vl:.3f} m/s, more than 0.5 % apart")

    shift_eig = v_eig[DELAY_S] - v_eig[0.0]
    for label in ("master", "DwtLoop"):
        shift = speeds[label, DELAY_S] - speeds[label, 0.0]
        report(f"{case}: flutter speed shift of a {DELAY_S * 1e3:g} ms delay: {label} {shift:+.3f} m/s, "
               f"delay_study (eigen) {shift_eig:+.3f} m/s, ratio {shift / shift_eig:.3f}")
        assert np.sign(shift) == np.sign(shift_eig) and abs(shift / shift_eig - 1) < 0.3, (
            f"{label}: a {DELAY_S} s delay moves the flutter speed by {shift:+.3f} m/s, "
            f"delay_study predicts {shift_eig:+.3f} m/s (allowed: same sign, within 30 %)")


# ---- c. what the latency costs ----------------------------------------------------------------------


@pytest.mark.parametrize("case", FAMILY_CASES)
def test_latency_moves_the_flutter_speed_as_the_eigenvalues_predict(case, tmp_path):
    fam = family_info(case)
    f = fam["controlled_loop_flutter_frequency_hz"]
    disp = names(len(fam["points"]), ["point_displacement"])
    eig = {True: fam["controlled_loop_flutter_speed_m_s"], False: fam["controlled_loop_flutter_speed_zero_latency_m_s"]}
    speeds = {}
    with Master(family_dir(case), loop=True, unzip_root=tmp_path) as loop1:
        for lat in (True, False):
            def rate(v, lat=lat):
                return growth_rate(loop1.run(v, RUN_S, disp, start={"DwtLoop": {"computational_latency": lat}}), f)
            speeds[lat], tried = zero_of(rate, eig[lat])
            report(f"{case}: DwtLoop flutter speed, computational_latency={lat}: {speeds[lat]:.3f} m/s from "
                   f"{len(tried)} runs of {RUN_S} s (eigen {eig[lat]:.3f} m/s)")
    shift, shift_eig = speeds[True] - speeds[False], eig[True] - eig[False]
    report(f"{case}: the {fam['latency_s'] * 1e3:g} ms latency moves the controlled flutter speed by {shift:+.3f} m/s "
           f"(DwtLoop) and {shift_eig:+.3f} m/s (eigenvalues)")
    # the two answers bracket the same small shift; the time loop's own resolution is ~0.05 m/s
    assert abs(shift - shift_eig) < 0.3 * abs(shift_eig) + 0.05, (
        f"the latency moves DwtLoop's flutter speed by {shift:+.3f} m/s, the eigenvalue loop predicts {shift_eig:+.3f}")


# ---- d. a velocity ramp through DwtLoop's input --------------------------------------------------------


def ramp_onset(r, window_s: float) -> float:
    """Time of the minimum of the log-RMS displacement envelope over windows of window_s (the first
    window, the pluck's transients, left out), refined by a parabola through it and its neighbours."""
    u = r.kind("point_displacement")
    h = r.t[1] - r.t[0]
    w = int(round(window_s / h))
    nw = len(u) // w
    env = 0.5 * np.log((u[: nw * w] ** 2).reshape(nw, w * u.shape[1]).mean(axis=1))
    i = 1 + int(np.argmin(env[1:]))
    assert 2 <= i < nw - 1, f"the envelope's minimum is at an end of the ramp (window {i} of {nw}): no onset inside"
    y0, y1, y2 = env[i - 1 : i + 2]
    den = y0 - 2 * y1 + y2
    shift = 0.5 * (y0 - y2) / den if den > 0 else 0.0
    return (i + 0.5 + float(np.clip(shift, -1, 1))) * w * h


def test_ramp_onset(fam, loop1, tmp_path):
    nodes = ",".join(str(n) for n in fam["points"])
    cmd = [str(ref.dwt_bin()), "loop", CASE, "--method", "time", "--actuation", "controlled",
           "--ramp-rate", str(RAMP_RATE), "--nodes", nodes, "--json", "-o", str(tmp_path)]
    p = subprocess.run(cmd, capture_output=True, text=True, env=os.environ)
    assert p.returncode == 0, f"{' '.join(cmd)} failed:\n{p.stderr[-2000:]}"
    dwt = json.loads(p.stdout)
    assert dwt["points"] == fam["points"], f"dwt loop used points {dwt['points']}, the family {fam['points']}"
    ramp = dwt["ramp"]
    assert ramp["onset_m_s"] is not None, f"dwt found no onset in its ramp: {ramp}"
    window = dwt["time"]["window_s"]
    start = ramp["start_m_s"]  # 0.97 x dwt's own time-domain flutter speed
    v_eig = fam["controlled_loop_flutter_speed_m_s"]
    assert abs(start / (0.97 * v_eig) - 1) < 0.01, f"dwt's ramp starts at {start} m/s, not near 0.97 x {v_eig}"
    run_s = (1.03 * v_eig - start) / RAMP_RATE + 1.0  # well past the onset
    r = loop1.run(lambda t: start + RAMP_RATE * t, run_s, names(len(fam["points"]), ["point_displacement"]))
    onset = start + RAMP_RATE * ramp_onset(r, window)
    dwt_eig = dwt["eigen_speed_m_s"]
    report(f"ramp {RAMP_RATE} m/s^2 from {start:.3f} m/s: onset through DwtLoop {onset:.3f} m/s (eigen {v_eig:.3f} m/s, "
           f"one-step latency, controller designed for it); dwt loop --method time {ramp['onset_m_s']:.3f} m/s "
           f"(eigen {dwt_eig:.3f} m/s, zero latency, its own controller)")
    # Against the eigenvalue speed: the envelope lags sigma(V(t)) by about a window, i.e. rate x window
    # (src/closed_loop/detect.rs), and the onset sits after the speed, never before it by more than a
    # quarter of that.
    bias = onset - v_eig
    assert -0.25 * RAMP_RATE * window < bias < RAMP_RATE * window, (
        f"ramp onset {onset:.3f} m/s is {bias:+.3f} m/s off the eigen speed {v_eig:.3f} m/s; "
        f"a ramp at {RAMP_RATE} m/s^2 with {window} s windows allows 0 .. {RAMP_RATE * window:.2f} m/s")
    # `dwt loop` runs the zero-latency loop with a controller designed for it: the same envelope on
    # another loop, so the two onsets differ as the two loops' eigenvalue speeds do, within the bias band.
    diff, diff_eig = onset - ramp["onset_m_s"], v_eig - dwt_eig
    tol = 0.25 * RAMP_RATE * window
    assert abs(diff - diff_eig) < tol, (
        f"DwtLoop's onset is {diff:+.3f} m/s from dwt loop's, their eigen speeds {diff_eig:+.3f} m/s (tolerance {tol:.3f})")
