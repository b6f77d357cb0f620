"""The FMU family (issue 12) through fmpy: DwtLoop, DwtRig at the loop's points, DwtAero, DwtController.

* `fmpy simulate DwtLoop.fmu` from the command line (start values only) decays at 10 % below the reference
  flutter speed and grows at 10 % above.
* The declared <Outputs> dependencies of every FMU equal what probing finds: an output changes when one
  input is perturbed at a communication point exactly when the model description says it depends on it.
* The numbers `dwt fmu` wrote into family.json are those of `dwt loop --method eigen` for the same loop
  (the ideal loop without the family's latency, which `dwt loop` does not run).
* Seeded random legal and illegal call sequences (thousands over the four FMUs) never crash the host and
  return the status the FMI 2.0 state machine dictates.
* FMU state: get/set and serialize/deserialize restore the outputs bit for bit, mid-run, with noise.
* Ten instances stepped from several threads keep separate state (each equals its single-thread run).
* Integer and Boolean variables go through fmi2Set/GetInteger/Boolean with their bounds; fixed parameters
  are refused in step mode, the tunable density is accepted.
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import threading

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

import dwt_reference as ref
from conftest import report
from dwt_reference import LogCapture
from fmi_state_machine import walk
from fmu_family import FAMILY_CASES, family_dir, family_fmu, family_info

NAMES = ["DwtLoop", "DwtRig", "DwtAero", "DwtController"]


class Slave:
    """One instance of a family FMU with name-based access."""

    _unzipped: dict = {}

    def __init__(self, name: str, case: str = "paper-plate", instance: str | None = None, log: LogCapture | None = None):
        path = family_fmu(name, case)
        key = str(path)
        if key not in Slave._unzipped:
            Slave._unzipped[key] = (read_model_description(key), extract(key))
        self.md, unzip = Slave._unzipped[key]
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.log = log or LogCapture()
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=unzip,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance or name,
        )
        self.fmu.instantiate(callbacks=self.log.callbacks)
        self.t = 0.0

    def init(self, **start):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        if start:
            self.set(**start)
        self.fmu.exitInitializationMode()
        return self

    def set(self, **values):
        for k, v in values.items():
            kind = self.vars[k].type
            if kind == "Integer":
                self.fmu.setInteger([self.vr[k]], [int(v)])
            elif kind == "Boolean":
                self.fmu.setBoolean([self.vr[k]], [bool(v)])
            else:
                self.fmu.setReal([self.vr[k]], [float(v)])

    def get(self, *names) -> list[float]:
        return self.fmu.getReal([self.vr[n] for n in names])

    def outputs(self) -> list[str]:
        return [v.name for v in self.md.modelVariables if v.causality == "output"]

    def inputs(self) -> list[str]:
        return [v.name for v in self.md.modelVariables if v.causality == "input"]

    def step(self, h: float, n: int = 1):
        for _ in range(n):
            self.fmu.doStep(self.t, h)
            self.t += h

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def _info(case="paper-plate"):
    return family_info(case)


# ---- fmpy simulate on the command line -------------------------------------------------------------


@pytest.mark.parametrize("case", FAMILY_CASES)
def test_fmpy_simulate_dwtloop_decays_below_and_grows_above_flutter(case, scratch):
    info = _info(case)
    fmu = family_fmu("DwtLoop", case)
    v_ref = info["reference_flutter_speed_m_s"]
    md = read_model_description(str(fmu))
    start = float(next(v.start for v in md.modelVariables if v.name == "flow_velocity"))
    # the start value is 10 % below the reference: `fmpy simulate` with start values only
    assert start == pytest.approx(0.9 * v_ref, rel=1e-12)
    growth = {}
    for label, extra in [("below", []), ("above", ["--start-values", "flow_velocity", str(1.1 * v_ref)])]:
        out = scratch / f"loop-{case}-{label}.csv"
        p = subprocess.run(
            [sys.executable, "-m", "fmpy", "simulate", str(fmu), "--output-file", str(out), *extra],
            capture_output=True, text=True, timeout=300,
        )
        assert p.returncode == 0, p.stdout + p.stderr
        with open(out, newline="") as f:
            rows = list(csv.reader(f))
        header, data = rows[0], np.array(rows[1:], dtype=float)
        t = data[:, 0]
        u = np.stack([data[:, header.index(f"point_displacement[{i + 1}]")] for i in range(len(info["points"]))], 1)
        assert t[-1] == pytest.approx(float(md.defaultExperiment.stopTime))
        # log-RMS envelope slope over the second half (0.1 s windows)
        w = int(round(0.1 / (t[1] - t[0])))
        n = (len(t) // w) * w
        rms = np.sqrt((u[:n] ** 2).sum(1).reshape(-1, w).mean(1))
        half = len(rms) // 2
        slope = np.polyfit(np.arange(half, len(rms)) * 0.1, np.log(rms[half:]), 1)[0]
        growth[label] = slope
        # the FMU's own running estimate has the same sign
        g_fmu = data[-1, header.index("growth_rate")]
        assert np.sign(g_fmu) == np.sign(slope), (label, g_fmu, slope)
    report(f"fmpy simulate DwtLoop ({case}): growth rate {growth['below']:+.3f} 1/s at 0.9 V_ref, {growth['above']:+.3f} 1/s at 1.1 V_ref")
    assert growth["below"] < -0.1 and growth["above"] > 0.1, growth


# ---- family.json against the CLI -------------------------------------------------------------------


def test_family_speeds_are_those_of_dwt_loop(scratch):
    info = _info()
    nodes = ",".join(map(str, info["points"]))
    modes = ",".join(map(str, info["aero_modes"]))
    # `dwt loop` runs without the family's computational latency, and its controller is designed for
    # zero latency: the ideal loop (no controller) without latency is the number both compute
    cmd = [str(ref.dwt_bin()), "loop", "paper-plate", "--method", "eigen", "--actuation", "ideal",
           "--nodes", nodes, "--aero-modes", modes, "--json", "-o", str(scratch / "loop-eigen")]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    speed = out["eigen_speed_m_s"]
    assert speed == pytest.approx(info["ideal_loop_flutter_speed_zero_latency_m_s"], rel=1e-9), (out, info)
    v_ref = info["reference_flutter_speed_m_s"]
    for key in ("ideal_loop_flutter_speed_m_s", "controlled_loop_flutter_speed_m_s",
                "controlled_loop_flutter_speed_zero_latency_m_s"):
        assert v_ref < info[key] < 1.05 * v_ref, (key, info[key], v_ref)
    # a delay on the aero path raises the ideal loop's speed here (family.json's delay study does too)
    assert info["ideal_loop_flutter_speed_m_s"] > info["ideal_loop_flutter_speed_zero_latency_m_s"]


# ---- declared dependencies against probing ----------------------------------------------------------


def _declared(md) -> dict[str, set[str]]:
    by_index = {i + 1: v.name for i, v in enumerate(md.modelVariables)}
    return {u.variable.name: {d.name for d in (u.dependencies or [])} for u in md.outputs}


@pytest.mark.parametrize("name", NAMES)
def test_declared_dependencies_match_probing(name):
    s = Slave(name, instance=f"probe-{name}")
    s.init()
    h = _info()["step_s"]
    # a state away from rest: a few steps with inputs that are not zero
    rng = np.random.default_rng(3)
    base = {}
    for k in s.inputs():
        v = s.get(k)[0]
        base[k] = v + (0.0 if k == "flow_velocity" else float(rng.normal()) * (1e-3 if "point" in k else 1.0))
    s.set(**base)
    s.step(h, 30)
    outs = s.outputs()
    y0 = np.array(s.get(*outs))
    found = {o: set() for o in outs}
    for k in s.inputs():
        v = s.get(k)[0]
        dv = 0.01 * abs(v) if v != 0.0 else 1e-3
        s.set(**{k: v + dv})
        y1 = np.array(s.get(*outs))
        s.set(**{k: v})
        assert np.array_equal(np.array(s.get(*outs)), y0), f"{name}: outputs did not come back after restoring {k}"
        for o, a, b in zip(outs, y0, y1):
            if a != b:
                found[o].add(k)
    declared = _declared(s.md)
    wrong = {o: (sorted(declared[o]), sorted(found[o])) for o in outs if declared[o] != found[o]}
    assert not wrong, f"{name}: output: (declared, probed) {wrong}"
    n_dep = sum(len(v) for v in declared.values())
    report(f"{name}: {len(outs)} outputs, {n_dep} declared direct dependencies, all confirmed by probing")
    s.free()


# ---- random call sequences ----------------------------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_random_call_sequences_follow_the_state_machine(name):
    rng = np.random.default_rng(sum(map(ord, name)))
    log = LogCapture()
    s = Slave(name, instance=f"R-{name}", log=log)
    h = _info()["step_s"]
    an_input = s.inputs()[-1]
    lo, hi = (100.0, 300.0) if an_input == "flow_velocity" else (-1e-3, 1e-3)
    an_output = s.outputs()[0]
    actions = {
        "getReal": lambda: s.get(an_output),
        "setInput": lambda: s.set(**{an_input: float(rng.uniform(lo, hi))}),
        "setNaN": lambda: s.set(**{an_input: float("nan")}),
    }

    def refusal(where, log):
        assert any(r.status >= 3 for r in log.records), f"{name} {where}: no error logged"

    counts = walk(s.fmu, log, rng, 1000, h, actions, refusal, with_failing=True)
    assert counts.get("doStep", 0) >= 20 and counts.get("terminate", 0) >= 2, counts
    s.fmu.freeInstance()


# ---- FMU state ------------------------------------------------------------------------------------------


def _drive(s: Slave, k: int) -> dict:
    """Inputs that change every step (deterministic), for the non-loop FMUs."""
    vals = {}
    for i, name in enumerate(s.inputs()):
        if name == "flow_velocity":
            continue
        scale = 1e-3 if "point" in name else 1.0
        vals[name] = scale * np.sin(0.01 * k * (i + 1))
    return vals


def _run(s: Slave, h: float, k0: int, k1: int, outs: list[str] | None = None) -> np.ndarray:
    """Steps k0..k1 with the deterministic drive, recording `outs` after each step when given."""
    rec = []
    for k in range(k0, k1):
        s.set(**_drive(s, k))
        s.step(h)
        if outs:
            rec.append(s.get(*outs))
    return np.array(rec)


@pytest.mark.parametrize("name", NAMES)
def test_fmu_state_round_trips_bit_for_bit(name):
    h = _info()["step_s"]
    start = {"noise_level": 0.05, "noise_model": 3, "seed": 7} if name == "DwtLoop" else {}
    s = Slave(name, instance=f"S-{name}").init(**start)
    outs = s.outputs()
    _run(s, h, 0, 200)
    state = s.fmu.getFMUstate()
    blob = s.fmu.serializeFMUstate(state)
    ref_run = _run(s, h, 200, 400, outs)
    # back to the snapshot in the same instance
    s.fmu.setFMUstate(state)
    s.t = 200 * h
    again = _run(s, h, 200, 400, outs)
    assert np.array_equal(again, ref_run), f"{name}: setFMUstate does not reproduce"
    # and in a fresh instance through the serialized bytes
    o = Slave(name, instance=f"S2-{name}").init(**start)
    o.fmu.setFMUstate(o.fmu.deSerializeFMUstate(blob))
    o.t = 200 * h
    other = _run(o, h, 200, 400, outs)
    assert np.array_equal(other, ref_run), f"{name}: deserialized state does not reproduce"
    report(f"{name}: FMU state {len(blob)} bytes, restores 200 steps of {len(outs)} outputs bit for bit")
    s.free()
    o.free()


# ---- threads ------------------------------------------------------------------------------------------


def test_ten_loop_instances_on_threads_keep_separate_state():
    info = _info()
    h = 10 * info["step_s"]  # 1 ms communication steps, 10 loop steps each
    speeds = np.linspace(0.85, 1.05, 10) * info["controlled_loop_flutter_speed_m_s"]

    def run(k, out):
        s = Slave("DwtLoop", instance=f"thread-{k}").init(flow_velocity=float(speeds[k]))
        rec = []
        for _ in range(500):
            s.step(h)
            rec.append(s.get("point_displacement[1]", "force_reference[1]"))
        out[k] = np.array(rec)
        s.free()

    alone = {}
    for k in range(10):
        run(k, alone)
    together = {}
    threads = [threading.Thread(target=run, args=(k, together)) for k in range(10)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for k in range(10):
        assert np.array_equal(alone[k], together[k]), f"instance {k} differs when run beside the others"
    # and they are different runs (the speeds differ)
    assert not np.array_equal(alone[0], alone[9])


# ---- typed variables and variability ---------------------------------------------------------------------


def test_integer_boolean_and_tunable_variables():
    log = LogCapture()
    s = Slave("DwtLoop", instance="typed", log=log)
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    vr = s.vr
    assert s.fmu.getInteger([vr["noise_model"], vr["seed"]]) == [1, 1]
    # the one-step computational latency is on by default (the split family's timing)
    assert s.fmu.getBoolean([vr["delay_compensation"], vr["computational_latency"]]) == [False, True]
    s.fmu.setInteger([vr["seed"]], [42])
    s.fmu.setBoolean([vr["delay_compensation"]], [True])
    assert s.fmu.getInteger([vr["seed"]]) == [42] and s.fmu.getBoolean([vr["delay_compensation"]]) == [True]
    # a Real call on an Integer and an Integer out of its declared range are errors naming the variable
    with pytest.raises(FMICallException):
        s.fmu.getReal([vr["seed"]])
    assert any("seed" in m and "Integer" in m for m in log.messages(3)), log.text()
    s.fmu.reset()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    log.clear()
    with pytest.raises(FMICallException):
        s.fmu.setInteger([vr["noise_model"]], [4])
    assert any("noise_model" in m and "<= 3" in m for m in log.messages(3)), log.text()
    s.fmu.reset()
    s.init()
    h = _info()["step_s"]
    s.step(h, 5)
    # tunable density in step mode: accepted; a fixed parameter: refused, naming it
    s.set(density=0.5 * s.get("density")[0])
    s.step(h)
    log.clear()
    with pytest.raises(FMICallException):
        s.set(delay_s=1e-3)
    assert any("delay_s" in m and "fixed" in m for m in log.messages(3)), log.text()
    s.fmu.freeInstance()


def test_loop_parameters_change_the_run_as_they_should():
    info = _info()
    h = 10 * info["step_s"]
    v = 0.95 * info["controlled_loop_flutter_speed_m_s"]

    def run(**start):
        s = Slave("DwtLoop", instance="params").init(flow_velocity=v, **start)
        rec = []
        for _ in range(300):
            s.step(h)
            rec.append(s.get("point_displacement[1]", "force_reference[1]", "exciter_force[1]"))
        s.free()
        return np.array(rec)

    nominal = run()
    assert np.array_equal(nominal, run()), "two identical runs differ"
    noisy_a = run(noise_level=0.05, noise_model=1, seed=1)
    noisy_b = run(noise_level=0.05, noise_model=1, seed=2)
    assert not np.array_equal(noisy_a, nominal) and not np.array_equal(noisy_a, noisy_b)
    assert np.array_equal(noisy_a, run(noise_level=0.05, noise_model=1, seed=1)), "the seed does not fix the noise"
    # a weaker amplifier: the controller (designed for the nominal rig) tracks worse, the run changes
    weak = run(**{"exciter_scale.amplifier_gain": 0.8})
    err_nom = np.sqrt(np.mean((nominal[:, 1] - nominal[:, 2]) ** 2))
    err_weak = np.sqrt(np.mean((weak[:, 1] - weak[:, 2]) ** 2))
    report(f"DwtLoop force-tracking RMS error {err_nom:.3g} N nominal, {err_weak:.3g} N with 0.8 x amplifier gain")
    assert err_weak > err_nom
