"""FMI 2.0 robustness of DwtRig through fmpy: every misuse gets fmi2Error (fmpy raises
FMICallException, which it does for any status above fmi2Warning) and one logged message naming the
problem, the process lives on, and fmi2Reset brings the instance back to a normal run. Then:
instantiate failures (GUID, resources, type, URIs), NULL arguments (in a child process, so a crash
could not take pytest down), two independent instances in one process, FMU-state get/set and
serialize/deserialize, and the effect of exciter parameters on the DC coil current.

Messages are captured by dwt_reference.LogCapture (a logger per instance; see there why not
fmpy's addLoggerProxy). The FMU must always log with the format "%s" and the message as its
argument, so a '%' in a message is never interpreted; every record is checked for that.
"""

import ctypes
import json
import math
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2CoSimulation, fmi2LastSuccessfulTime, fmi2ModelExchange

import dwt_reference as ref
from fmi_state_machine import walk
from dwt_reference import LogCapture, RigInstance

CASE = "paper-plate"
H = 1e-4
N_NORMAL = 300  # 30 ms of 1 V on amplifier 1


def expect_error(log: LogCapture, call, *fragments, function=None):
    """Run call(); it must raise FMICallException with fmi2Error and log one error message
    that contains every fragment. Returns the message."""
    log.clear()
    with pytest.raises(FMICallException) as e:
        call()
    assert e.value.status == 3, f"expected fmi2Error, got status {e.value.status}"
    if function:
        assert e.value.function == function
    errors = [r for r in log.records if r.status >= 3]
    assert len(errors) == 1, log.text()
    msg = errors[0].message
    for frag in fragments:
        assert frag in msg, f"{frag!r} not in {msg!r}"
    assert all(r.fmt == "%s" for r in log.records)
    return msg


def normal_run(inst: RigInstance) -> np.ndarray:
    """Initialize and run N_NORMAL steps of 1 V on amplifier 1; all outputs at every step."""
    inst.initialize()
    U = np.zeros((N_NORMAL, inst.j))
    U[:, 0] = 1.0
    outs = [vr for kind in ref.OUTPUT_KINDS for vr in inst.vrs(kind)]
    return inst.run(U, H, outs)


@pytest.fixture(scope="module")
def baseline(extracted):
    unzip, md = extracted(CASE)
    inst = RigInstance(unzip, md, name="baseline").instantiate()
    try:
        return normal_run(inst)
    finally:
        inst.free()


def test_baseline_is_the_reference_step_response(baseline, reference):
    r = reference(CASE)
    t = np.arange(N_NORMAL) * H
    y = r.step_response(t, np.eye(r.n_exciters)[0])
    want = np.hstack([y[kind] for kind in ref.OUTPUT_KINDS])
    scale = np.max(np.abs(want), axis=0)
    assert np.all(np.max(np.abs(baseline - want), axis=0) <= 1e-6 * scale)


def assert_like_baseline(inst, baseline):
    y = normal_run(inst)
    np.testing.assert_allclose(y, baseline, rtol=1e-12, atol=1e-15)


# ---- misuse: (phase to reach first, the call, fragments the message must contain) ----------------

V1 = "amplifier_voltage[1]"


def _set(name, value):
    return lambda i: i.set(**{name: value})


SCENARIOS = {
    "doStep before initialization": ("instantiated", lambda i: i.fmu.doStep(0.0, H), ["fmi2DoStep", "Illegal call sequence"]),
    "doStep in initialization mode": ("init", lambda i: i.fmu.doStep(0.0, H), ["fmi2DoStep", "Illegal call sequence"]),
    "setupExperiment with a NaN start time": (
        "instantiated",
        lambda i: i.fmu.setupExperiment(startTime=math.nan),
        ["fmi2SetupExperiment", "startTime = NaN", "finite"],
    ),
    "setupExperiment with stopTime < startTime": (
        "instantiated",
        lambda i: i.fmu.setupExperiment(startTime=1.0, stopTime=0.5),
        ["stopTime = 0.5", "startTime = 1"],
    ),
    "getReal before initialization mode": ("instantiated", lambda i: i.fmu.getReal([1]), ["fmi2GetReal", "Illegal call sequence"]),
    "exitInitializationMode twice": ("running", lambda i: i.fmu.exitInitializationMode(), ["Illegal call sequence"]),
    "doStep after terminate": ("terminated", lambda i: i.fmu.doStep(i.time, H), ["fmi2DoStep", "Illegal call sequence"]),
    "step size zero": ("running", lambda i: i.fmu.doStep(i.time, 0.0), ["step size must be > 0", "was 0"]),
    "step size negative": ("running", lambda i: i.fmu.doStep(i.time, -H), ["step size must be > 0", "-0.0001"]),
    "step size NaN": ("running", lambda i: i.fmu.doStep(i.time, math.nan), ["step size must be > 0", "NaN"]),
    "step from a time that is not the current time": (
        "running",
        lambda i: i.fmu.doStep(0.5, H),
        ["currentCommunicationPoint", "current time 0.0002", "but was 0.5"],
    ),
    "step not a whole multiple of internal_step_s": (
        "running",
        lambda i: i.fmu.doStep(i.time, 1.5 * H),
        ["0.00015", "not a whole multiple of internal_step_s", "0.0001"],
    ),
    "step shorter than internal_step_s": ("running", lambda i: i.fmu.doStep(i.time, 0.5 * H), ["not a whole multiple"]),
    "getReal of an unknown value reference": ("running", lambda i: i.fmu.getReal([9999]), ["unknown value reference 9999"]),
    "getReal of value reference 0 (references are 1-based)": ("running", lambda i: i.fmu.getReal([0]), ["unknown value reference 0"]),
    "setReal of an unknown value reference": ("running", lambda i: i.fmu.setReal([9999], [1.0]), ["unknown value reference 9999"]),
    "getInteger (no Integer variables)": ("running", lambda i: i.fmu.getInteger([1]), ["unknown value reference 1", "Integer"]),
    "setBoolean (no Boolean variables)": ("running", lambda i: i.fmu.setBoolean([1], [True]), ["unknown value reference 1", "Boolean"]),
    "NaN on an input": ("running", _set(V1, math.nan), [V1, "NaN", "finite"]),
    "Inf on an input": ("running", _set(V1, math.inf), [V1, "inf", "finite"]),
    "-Inf on an input before initialization": ("init", _set(V1, -math.inf), [V1, "inf", "finite"]),
    "negative resistance before initialization": (
        "init",
        _set("exciter[1].resistance_ohm", -0.5),
        ["exciter[1].resistance_ohm", "-0.5", "> 0"],
    ),
    "zero inductance before initialization": (
        "init",
        _set("exciter[1].inductance_h", 0.0),
        ["exciter[1].inductance_h", "= 0", "> 0"],
    ),
    "negative damping in Instantiated state": (
        "instantiated",
        _set("exciter[2].damping_n_s_m", -1.0),
        ["exciter[2].damping_n_s_m", "-1", ">= 0"],
    ),
    "NaN internal_step_s": ("init", _set("internal_step_s", math.nan), ["internal_step_s", "NaN"]),
    "fixed parameter after initialization": (
        "running",
        _set("exciter[1].mass_kg", 1.0),
        ["exciter[1].mass_kg", "fixed parameter", "fmi2ExitInitializationMode"],
    ),
    "internal_step_s after initialization": ("running", _set("internal_step_s", 1e-3), ["internal_step_s", "fixed parameter"]),
    "setting an output": ("running", _set("exciter_force[1]", 1.0), ["exciter_force[1]", "output"]),
    "setting an output in initialization mode": ("init", _set("coil_current[2]", 0.0), ["coil_current[2]", "output"]),
}


def reach(inst: RigInstance, phase: str):
    """Bring a fresh instance to `phase`; "running" has taken two good steps (t = 2 h)."""
    inst.time = 0.0
    if phase == "instantiated":
        return
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    if phase == "init":
        return
    inst.fmu.exitInitializationMode()
    inst.set(**{V1: 0.5})
    inst.fmu.doStep(0.0, H)
    inst.fmu.doStep(H, H)
    inst.time = 2 * H
    if phase == "terminated":
        inst.fmu.terminate()


@pytest.mark.parametrize("what", list(SCENARIOS))
def test_misuse_is_an_error_and_reset_recovers(what, rig, baseline):
    phase, call, fragments = SCENARIOS[what]
    log = LogCapture()
    inst = rig(CASE, name="misuse", log=log)
    reach(inst, phase)
    msg = expect_error(log, lambda: call(inst), *fragments)
    assert log.records[-1].instance == "misuse"
    assert msg
    # The instance is unusable until reset; reset then a normal run gives the normal result.
    log.clear()
    inst.fmu.reset()
    assert_like_baseline(inst, baseline)
    assert not [r for r in log.records if r.status >= 1], log.text()


def test_error_state_refuses_steps_until_reset(rig, baseline):
    log = LogCapture()
    inst = rig(CASE, log=log)
    reach(inst, "running")
    expect_error(log, lambda: inst.fmu.doStep(2 * H, 0.0), "step size must be > 0")
    # FMI 2.0: after fmi2Error only reset/free (or a stored state) may follow.
    expect_error(log, lambda: inst.fmu.doStep(2 * H, H), "Illegal call sequence", "Error")
    expect_error(log, lambda: inst.set(**{V1: 1.0}), "Illegal call sequence")
    inst.fmu.reset()
    assert_like_baseline(inst, baseline)


def test_reset_restores_nominal_parameters(rig, baseline):
    inst = rig(CASE)
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.set(**{"exciter[1].resistance_ohm": 2.0, "internal_step_s": 5e-4})
    inst.fmu.exitInitializationMode()
    inst.fmu.doStep(0.0, 5e-4)
    inst.fmu.reset()
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    assert inst.get("exciter[1].resistance_ohm", "internal_step_s") == [0.52, 1e-4]
    inst.fmu.reset()
    assert_like_baseline(inst, baseline)


def test_terminate_then_reset(rig, baseline):
    inst = rig(CASE)
    normal_run(inst)
    inst.fmu.terminate()
    inst.fmu.reset()
    assert_like_baseline(inst, baseline)


def test_last_successful_time(rig):
    inst = rig(CASE)
    inst.initialize()
    for k in range(3):
        inst.fmu.doStep(k * 5 * H, 5 * H)
    assert inst.fmu.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(15 * H, abs=1e-15)


def test_nonzero_start_time(rig, reference):
    inst = rig(CASE)
    inst.fmu.setupExperiment(startTime=1.0)
    inst.fmu.enterInitializationMode()
    inst.fmu.exitInitializationMode()
    inst.set(**{V1: 1.0})
    for k in range(10):
        inst.fmu.doStep(1.0 + k * H, H)
    assert inst.fmu.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(1.0 + 10 * H, abs=1e-12)
    r = reference(CASE)
    want = r.step_response(np.array([10 * H]), np.eye(r.n_exciters)[0])["coil_current"][0]
    np.testing.assert_allclose(inst.fmu.getReal(inst.vrs("coil_current")), want, rtol=1e-9, atol=1e-12)


def test_input_set_before_initialization_survives_a_parameter_change(rig, reference):
    inst = rig(CASE)
    inst.set(**{V1: 1.0})  # Instantiated state
    inst.initialize({"exciter[1].resistance_ohm": 1.04})
    assert inst.get(V1) == [1.0]
    for k in range(10):
        inst.fmu.doStep(k * H, H)
    r = reference(CASE).with_params(0, resistance_ohm=1.04)
    want = r.step_response(np.array([10 * H]), np.eye(r.n_exciters)[0])["coil_current"][0]
    np.testing.assert_allclose(inst.fmu.getReal(inst.vrs("coil_current")), want, rtol=1e-9, atol=1e-12)


def test_changed_internal_step(rig, reference):
    """internal_step_s = 5e-4 set before initialization: 5e-4 steps work and sample the model at
    5e-4 (the response equals the reference step response), 1e-4 steps are refused."""
    log = LogCapture()
    inst = rig(CASE, log=log)
    inst.initialize({"internal_step_s": 5e-4})
    U = np.zeros((40, inst.j))
    U[:, 0] = 1.0
    y = inst.run(U, 5e-4, inst.vrs("exciter_force"))
    r = reference(CASE)
    want = r.step_response(np.arange(40) * 5e-4, np.eye(r.n_exciters)[0])["exciter_force"]
    assert np.max(np.abs(y - want)) < 1e-6 * np.max(np.abs(want))
    expect_error(log, lambda: inst.fmu.doStep(40 * 5e-4, 1e-4), "not a whole multiple", "internal_step_s = 0.0005")


# ---- instantiate ---------------------------------------------------------------------------------


def test_wrong_guid_is_refused(extracted):
    unzip, md = extracted(CASE)
    log = LogCapture()
    wrong = "{00000000-0000-0000-0000-000000000000}"
    inst = RigInstance(unzip, md, log=log, guid=wrong)
    with pytest.raises(Exception, match="Failed to instantiate"):
        inst.instantiate()  # fmi2Instantiate returned NULL
    inst.fmu.freeLibrary()
    [rec] = log.records
    assert rec.status == 3 and rec.fmt == "%s"
    assert "GUID" in rec.message and wrong in rec.message and md.guid in rec.message


def test_missing_resources_is_refused(extracted, scratch):
    unzip, md = extracted(CASE)
    bare = scratch / "no-resources %s %n 100%"  # '%' must reach the logger as data, not format
    shutil.rmtree(bare, ignore_errors=True)
    shutil.copytree(unzip, bare)
    shutil.rmtree(bare / "resources")
    log = LogCapture()
    inst = RigInstance(str(bare), md, log=log)
    with pytest.raises(Exception, match="Failed to instantiate"):
        inst.instantiate()
    inst.fmu.freeLibrary()
    [rec] = log.records
    assert rec.status == 3 and rec.fmt == "%s"
    assert "resource" in rec.message and str(bare / "resources") in rec.message


def _raw_instantiate(inst: RigInstance, uri: str, kind=fmi2CoSimulation, name=b"raw"):
    c = inst.fmu.fmi2Instantiate(name, kind, inst.md.guid.encode(), uri.encode(), ctypes.byref(inst.log.callbacks), 0, 0)
    return c


def test_model_exchange_and_empty_name_are_refused(extracted):
    unzip, md = extracted(CASE)
    log = LogCapture()
    inst = RigInstance(unzip, md, log=log)
    uri = Path(unzip, "resources").as_uri()
    try:
        assert _raw_instantiate(inst, uri, kind=fmi2ModelExchange) is None
        assert "co-simulation" in log.records[-1].message.lower()
        assert _raw_instantiate(inst, uri, name=b"") is None
        assert "instanceName" in log.records[-1].message
    finally:
        inst.fmu.freeLibrary()


def test_resource_uri_forms(extracted, scratch):
    """file:/p, file:///p, file:////p, file://localhost/p, a bare path and percent escapes all
    name the same directory (docs/fmu.md)."""
    unzip, md = extracted(CASE)
    spaced = scratch / "dir with space"
    escaped = scratch / "odd%dir ü"
    for d in (spaced, escaped):
        if not d.exists():
            shutil.copytree(unzip, d)
    res = str(spaced / "resources")
    forms = [
        "file:" + res,
        "file://" + res,
        "file:///" + res.lstrip("/"),
        "file:////" + res.lstrip("/"),
        "file://localhost" + res,
        res,
        (spaced / "resources").as_uri(),  # file:///.../dir%20with%20space/resources
        (escaped / "resources").as_uri(),  # %25 and UTF-8 escapes
        (spaced / "resources").as_uri() + "/",
    ]
    log = LogCapture()
    inst = RigInstance(unzip, md, log=log)
    try:
        for uri in forms:
            c = _raw_instantiate(inst, uri)
            assert c is not None, (uri, log.text())
            inst.fmu.fmi2FreeInstance(c)
        assert _raw_instantiate(inst, "http://example.org/resources") is None
        assert "not a file: URI" in log.records[-1].message
    finally:
        inst.fmu.freeLibrary()


# ---- NULL and foreign pointers, in a child process ----------------------------------------------

CHILD = textwrap.dedent(
    r"""
    import ctypes, json, sys
    sys.path.insert(0, sys.argv[1])
    import fmpy
    from dwt_reference import RigInstance
    unzip, fmu = sys.argv[2], sys.argv[3]
    md = fmpy.read_model_description(fmu)
    inst = RigInstance(unzip, md).instantiate().initialize()
    lib, c = inst.fmu.dll, inst.fmu.component
    lib.fmi2GetReal.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p]
    lib.fmi2SetReal.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p]
    lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    lib.fmi2GetFMUstate.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
    lib.fmi2SetFMUstate.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
    lib.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
    lib.fmi2Reset.argtypes = [ctypes.c_void_p]
    vals = (ctypes.c_double * 2)()
    foreign = (ctypes.c_double * 512)()  # zeroed, larger than an instance: no magic word in it
    out = {
        "getReal NULL vr": lib.fmi2GetReal(c, None, 2, vals),
        "getReal NULL values": lib.fmi2GetReal(c, (ctypes.c_uint * 2)(1, 2), 2, None),
        "getReal n = 0 NULL": lib.fmi2GetReal(c, None, 0, None),
        "setReal NULL values": lib.fmi2SetReal(c, (ctypes.c_uint * 1)(2), 1, None),
        "doStep NULL component": lib.fmi2DoStep(None, 0.0, 1e-4, 1),
        "doStep foreign pointer": lib.fmi2DoStep(ctypes.addressof(foreign), 0.0, 1e-4, 1),
        "getFMUstate NULL out": lib.fmi2GetFMUstate(c, None),
        "setFMUstate bogus handle": lib.fmi2SetFMUstate(c, ctypes.c_void_p(12345)),
    }
    lib.fmi2FreeInstance(None)
    out["reset after all that"] = lib.fmi2Reset(c)
    inst.fmu.fmi2FreeInstance(c)
    print(json.dumps(out))
    """
)


STALE_CHILD = textwrap.dedent(
    r"""
    import ctypes, json, sys
    sys.path.insert(0, sys.argv[1])
    import fmpy
    from dwt_reference import RigInstance
    unzip, fmu = sys.argv[2], sys.argv[3]
    md = fmpy.read_model_description(fmu)
    a = RigInstance(unzip, md, name="A").instantiate()
    lib, ca = a.fmu.dll, a.fmu.component
    lib.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
    lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    lib.fmi2Reset.argtypes = [ctypes.c_void_p]
    lib.fmi2FreeInstance(ca)
    b = RigInstance(unzip, md, name="B").instantiate().initialize()
    cb = b.fmu.component
    garbage = (ctypes.c_uint8 * 4096)(*([0xA5] * 4096))
    lib.fmi2FreeInstance(ca)  # second free of A: must not free B, even at A's old address
    lib.fmi2FreeInstance(ctypes.addressof(garbage))
    out = {
        "doStep on freed A": lib.fmi2DoStep(ca, 0.0, 1e-4, 1),
        "reset on garbage": lib.fmi2Reset(ctypes.addressof(garbage) + 8),
        "doStep on B": lib.fmi2DoStep(cb, 0.0, 1e-4, 1),
    }
    lib.fmi2FreeInstance(cb)
    out["doStep on freed B"] = lib.fmi2DoStep(cb, 1e-4, 1e-4, 1)
    print(json.dumps(out))
    """
)


def run_child(script, text, unzip):
    """Run a bad-pointer script in a child process (a crash must not take pytest down); its JSON result."""
    script.write_text(text)
    p = subprocess.run(
        [sys.executable, str(script), str(Path(__file__).parent), unzip, str(ref.case_fmu(CASE))],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert p.returncode == 0, f"child died (rc {p.returncode}): {p.stderr[-2000:]}"
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_double_free_and_stale_pointers_are_refused(extracted, scratch):
    """A freed handle is never dereferenced again (a registry of live handles, never reused)."""
    unzip, _ = extracted(CASE)
    res = run_child(scratch / "stale_child.py", STALE_CHILD, unzip)
    assert res == {"doStep on freed A": 3, "reset on garbage": 3, "doStep on B": 0, "doStep on freed B": 3}


def test_null_and_foreign_pointers_are_refused(extracted, scratch):
    unzip, _ = extracted(CASE)
    res = run_child(scratch / "null_child.py", CHILD, unzip)
    expected = {k: 3 for k in res}
    expected["getReal n = 0 NULL"] = 0
    expected["reset after all that"] = 0
    assert res == expected


# ---- several instances ---------------------------------------------------------------------------


def test_two_instances_keep_separate_state(rig, baseline):
    la, lb = LogCapture(), LogCapture()
    a = rig(CASE, name="A", log=la)
    b = rig(CASE, name="B", log=lb)
    a.initialize()
    b.initialize()
    outs = [vr for kind in ref.OUTPUT_KINDS for vr in a.vrs(kind)]
    vin = a.vrs("amplifier_voltage")
    ya, yb = [], []
    for k in range(N_NORMAL):  # interleaved, one step each
        ya.append(a.fmu.getReal(outs))
        yb.append(b.fmu.getReal(outs))
        a.fmu.setReal(vin, [1.0] + [0.0] * (a.j - 1))
        a.fmu.doStep(k * H, H)
        b.fmu.doStep(k * H, H)
    ya, yb = np.array(ya), np.array(yb)
    assert np.all(yb == 0.0), "the undriven instance moved"
    np.testing.assert_allclose(ya, baseline, rtol=1e-12, atol=1e-15)
    # Parameters and errors stay per instance too.
    expect_error(la, lambda: a.fmu.doStep(0.0, H), "currentCommunicationPoint")
    assert lb.records == [], lb.text()
    assert {r.instance for r in la.records} == {"A"}
    b.fmu.reset()
    b.fmu.setupExperiment(startTime=0.0)
    b.fmu.enterInitializationMode()
    assert b.get("exciter[1].resistance_ohm") == [0.52]


def test_instances_on_threads(rig, baseline):
    """Masters may step instances on several threads (ctypes drops the GIL during each call)."""
    import threading

    insts = [rig(CASE, name=f"T{k}") for k in range(2)]
    results = {}

    def work(k):
        results[k] = normal_run(insts[k])

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(2):
        np.testing.assert_allclose(results[k], baseline, rtol=1e-12, atol=1e-15)


def test_debug_logging_reports_calls(rig):
    log = LogCapture()
    inst = rig(CASE, name="D", log=log)
    inst.initialize()
    inst.fmu.setDebugLogging(True, [])
    inst.fmu.doStep(0.0, H)
    calls = [r for r in log.records if r.status == 0]
    assert any("fmi2DoStep" in r.message for r in calls), log.text()
    assert all(r.fmt == "%s" for r in log.records)
    inst.fmu.setDebugLogging(False, [])
    log.clear()
    inst.fmu.doStep(H, H)
    assert log.records == []


def test_second_design_in_the_same_process(rig, reference):
    """The two shipped FMUs share one .so: both instances live side by side."""
    p = rig("paper-plate", name="P")
    e = rig("experimental-plate", name="E")
    p.initialize()
    e.initialize()
    assert (p.j, e.j) == (4, 2)
    U = np.zeros((50, 2))
    U[:, 1] = 1.0
    ye = e.run(U, H, e.vrs("coil_current"))
    r = reference("experimental-plate")
    want = r.step_response(np.arange(50) * H, [0.0, 1.0])["coil_current"]
    assert np.max(np.abs(ye - want)) < 1e-6 * np.max(np.abs(want))
    assert p.fmu.getReal(p.vrs("coil_current")) == [0.0] * 4


# ---- FMU state ----------------------------------------------------------------------------------


def _inputs(n, j, seed):
    return np.random.default_rng(seed).uniform(-1.0, 1.0, size=(n, j))


def same(a, b):
    # A replay from a restored state repeats the same arithmetic: equal bit for bit.
    assert np.array_equal(np.asarray(a).view(np.uint64), np.asarray(b).view(np.uint64))


def test_fmu_state_round_trip(rig, extracted):
    inst = rig(CASE, name="S")
    inst.initialize()
    outs = [vr for kind in ref.OUTPUT_KINDS for vr in inst.vrs(kind)]
    U1, U2 = _inputs(100, inst.j, 1), _inputs(150, inst.j, 2)
    inst.run(U1, H, outs)
    state = inst.fmu.getFMUstate()
    y1 = inst.run(U2, H, outs, k0=100)
    assert inst.fmu.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(250 * H)

    inst.fmu.setFMUstate(state)
    assert inst.fmu.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(100 * H)
    y2 = inst.run(U2, H, outs, k0=100)  # the time is restored too: steps from t = 100 h are legal
    same(y2, y1)

    blob = inst.fmu.serializeFMUstate(state)
    assert isinstance(blob, bytes) and 0 < len(blob) < 4096  # what runs, not the design
    inst.fmu.freeFMUstate(state)
    state2 = inst.fmu.deSerializeFMUstate(blob)
    assert inst.fmu.serializeFMUstate(state2) == blob  # deserialize + serialize: the same bytes
    inst.fmu.setFMUstate(state2)
    same(inst.run(U2, H, outs, k0=100), y1)
    inst.fmu.freeFMUstate(state2)

    # The serialized state carries over to another instance of the same FMU.
    other = rig(CASE, name="S2")
    other.initialize()
    s3 = other.fmu.deSerializeFMUstate(blob)
    other.fmu.setFMUstate(s3)
    same(other.run(U2, H, outs, k0=100), y1)
    other.fmu.freeFMUstate(s3)


def test_fmu_state_restores_parameters_and_recovers_from_error(rig):
    log = LogCapture()
    inst = rig(CASE, name="P", log=log)
    inst.initialize({"exciter[1].resistance_ohm": 1.04})
    outs = inst.vrs("exciter_force")
    U = _inputs(80, inst.j, 3)
    state = inst.fmu.getFMUstate()
    y1 = inst.run(U, H, outs)
    # An error, then the stored state (FMI 2.0 §2.1.3 allows going on from it).
    expect_error(log, lambda: inst.fmu.doStep(0.0, -1.0), "step size")
    inst.fmu.setFMUstate(state)
    same(inst.run(U, H, outs), y1)
    blob = inst.fmu.serializeFMUstate(state)

    fresh = rig(CASE, name="Q")
    fresh.initialize()  # nominal R = 0.52; the state brings its own 1.04
    s = fresh.fmu.deSerializeFMUstate(blob)
    fresh.fmu.setFMUstate(s)
    assert fresh.get("exciter[1].resistance_ohm") == [1.04]
    same(fresh.run(U, H, outs), y1)


def test_fmu_state_restore_is_bit_exact(rig):
    inst = rig(CASE, name="X")
    inst.initialize()
    outs = [vr for kind in ref.OUTPUT_KINDS for vr in inst.vrs(kind)]
    inst.run(_inputs(100, inst.j, 1), H, outs)
    before = inst.fmu.getReal(outs)
    state = inst.fmu.getFMUstate()
    inst.fmu.setFMUstate(state)  # restoring the state just taken must change nothing
    assert inst.fmu.getReal(outs) == before


def test_foreign_or_garbage_state_is_refused(rig):
    log = LogCapture()
    e = rig("experimental-plate", name="E")
    e.initialize()
    blob_e = e.fmu.serializeFMUstate(e.fmu.getFMUstate())
    inst = rig(CASE, name="P", log=log)
    inst.initialize()
    expect_error(log, lambda: inst.fmu.deSerializeFMUstate(blob_e), "another FMU")
    inst.fmu.reset()
    inst.initialize()
    expect_error(log, lambda: inst.fmu.deSerializeFMUstate(b"not a state at all"), "not a serialized")
    # One flipped bit anywhere in a good state: refused by its checksum, never applied.
    inst.fmu.reset()  # out of the Error state the garbage left
    inst.initialize()
    blob = inst.fmu.serializeFMUstate(inst.fmu.getFMUstate())
    for k in (0, 7, len(blob) // 2, len(blob) - 9, len(blob) - 1):
        inst.fmu.reset()
        inst.initialize()
        bad = bytearray(blob)
        bad[k] ^= 0x04
        expect_error(log, lambda: inst.fmu.deSerializeFMUstate(bytes(bad)), "fmi2DeSerializeFMUstate")


# ---- stopTime, the Error-state policy, log categories ------------------------------------------------


def test_step_past_stop_time_is_an_error(rig):
    """FMI 2.0 §2.1.6: with stopTimeDefined, a doStep that ends past stopTime is an error."""
    log = LogCapture()
    inst = rig(CASE, log=log)
    inst.fmu.setupExperiment(startTime=0.0, stopTime=10 * H)
    inst.fmu.enterInitializationMode()
    inst.fmu.exitInitializationMode()
    for k in range(10):
        inst.fmu.doStep(k * H, H)  # the last one ends at stopTime (to rounding): legal
    expect_error(log, lambda: inst.fmu.doStep(10 * H, H), "ends at 0.0011", "past stopTime = 0.001 s")
    # Without a stop time the eleventh step is fine.
    inst.fmu.reset()
    inst.initialize()
    for k in range(11):
        inst.fmu.doStep(k * H, H)


def test_error_state_policy_as_documented(rig):
    """Any fmi2Error (an illegal call included) leaves the instance in Error, where (FMI 2.0 §4.2.4)
    reading values, the FMU-state functions, reset and free are accepted, and nothing else."""
    log = LogCapture()
    inst = rig(CASE, log=log)
    reach(inst, "running")
    state = inst.fmu.getFMUstate()
    y = inst.get("coil_current[1]")
    expect_error(log, lambda: inst.fmu.exitInitializationMode(), "Illegal call sequence", "StepComplete")
    # Error: values can be read and a state taken; nothing can be changed or stepped, no status read.
    assert inst.get("coil_current[1]") == y
    in_error = inst.fmu.getFMUstate()
    expect_error(log, lambda: inst.fmu.getRealStatus(fmi2LastSuccessfulTime), "fmi2GetRealStatus", "Error")
    expect_error(log, lambda: inst.fmu.doStep(2 * H, H), "fmi2DoStep", "Illegal call sequence", "Error")
    expect_error(log, lambda: inst.set(**{V1: 1.0}), "fmi2SetReal", "Error")
    expect_error(log, lambda: inst.fmu.terminate(), "fmi2Terminate", "Error")
    # A stored state brings it back to where the state was taken: stepping goes on ...
    inst.fmu.setFMUstate(state)
    assert inst.fmu.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(2 * H)
    inst.fmu.doStep(2 * H, H)
    # ... and the state taken in Error brings back Error, with the values it was taken with.
    inst.fmu.setFMUstate(in_error)
    assert inst.get("coil_current[1]") == y
    expect_error(log, lambda: inst.fmu.doStep(2 * H, H), "fmi2DoStep", "Illegal call sequence", "Error")
    inst.fmu.freeFMUstate(in_error)
    inst.fmu.freeFMUstate(state)
    # An illegal call before initialization is an error too; reset recovers.
    inst.fmu.reset()
    expect_error(log, lambda: inst.fmu.doStep(0.0, H), "Illegal call sequence", "Instantiated")
    expect_error(log, lambda: inst.fmu.setupExperiment(startTime=0.0), "Illegal call sequence", "Error")
    inst.fmu.reset()
    inst.initialize()
    inst.fmu.doStep(0.0, H)


def test_every_logged_category_is_declared(rig, extracted):
    _, md = extracted(CASE)
    declared = {c.name for c in md.logCategories}
    log = LogCapture()
    inst = rig(CASE, log=log)
    inst.fmu.setDebugLogging(True, [])
    reach(inst, "running")
    with pytest.raises(FMICallException):
        inst.fmu.doStep(0.0, H)
    inst.fmu.reset()
    inst.initialize()
    with pytest.raises(FMICallException) as e:
        inst.fmu.getStatus(0)  # fmi2Discard, logged
    assert e.value.status == 2
    used = {r.category for r in log.records}
    assert {"logCalls", "logStatusError", "logStatusDiscard"} <= used, used
    assert used <= declared, used - declared


# ---- random call sequences against an independent model of the state machine ----------------


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_random_call_sequences_follow_the_documented_state_machine(seed, rig):
    rng = np.random.default_rng(seed)
    log = LogCapture()
    inst = rig(CASE, name=f"R{seed}", log=log)
    actions = {
        "getReal": lambda: inst.get("point_velocity[1]"),
        "setInput": lambda: inst.set(**{V1: float(rng.uniform(-1, 1))}),
    }

    def refusal(where, log):
        # an illegal call is refused with one logged message naming the sequence error
        errors = [r for r in log.records if r.status >= 3]
        assert len(errors) == 1 and "Illegal call sequence" in errors[0].message, f"{where}\n{log.text()}"

    counts = walk(inst.fmu, log, rng, 600, H, actions, refusal)
    # The walk went through the interesting paths, not only through Error and reset.
    assert counts.get("doStep", 0) >= 20 and counts.get("terminate", 0) >= 3, counts


# ---- parameters: DC coil current ----------------------------------------------------------------


@pytest.mark.parametrize(
    "params",
    [
        {},
        {"exciter[1].resistance_ohm": 1.04},
        {"exciter[1].amplifier_gain": 2.0, "exciter[1].resistance_ohm": 0.26},
    ],
    ids=["nominal", "R=1.04", "G_V=2,R=0.26"],
)
def test_dc_coil_current_is_gain_times_volts_over_resistance(params, rig, reference):
    """1 V on amplifier 1, parameters set before initialization: the coil current settles to
    G_V V / R (no motion at DC, so no back-EMF) and the whole run follows the reference."""
    r = reference(CASE)
    changes = {k.split(".")[1]: v for k, v in params.items()}
    r = r.with_params(0, **changes) if changes else r
    inst = rig(CASE)
    inst.initialize(params)
    assert inst.get("exciter[1].resistance_ohm", "exciter[1].amplifier_gain") == [
        r.exciters[0].params["resistance_ohm"],
        r.exciters[0].params["amplifier_gain"],
    ]
    h = 0.01  # 100 internal steps per communication step
    n = int(math.ceil(30.0 / r.slowest_decay_rate() / h))  # e^-30: settled
    U = np.zeros((n + 1, inst.j))
    U[:, 0] = 1.0
    y = inst.run(U, h, inst.vrs("coil_current"))
    G, R = r.exciters[0].params["amplifier_gain"], r.exciters[0].params["resistance_ohm"]
    assert y[-1, 0] == pytest.approx(G * 1.0 / R, rel=1e-9)
    np.testing.assert_allclose(y[-1, 1:], 0.0, atol=1e-9)
    want = r.step_response(np.arange(n + 1) * h, np.eye(r.n_exciters)[0])["coil_current"]
    assert np.max(np.abs(y - want)) < 1e-6 * np.max(np.abs(want))
