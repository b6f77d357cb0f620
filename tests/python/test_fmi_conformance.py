"""FMI 2.0 conformance of the FMU family through fmpy, the reproductions of issue 20:

* a parameter that would size memory beyond its bound (delay_s = 1e6 s, 1e300 s) is a clean fmi2Error at
  the parameter with one log line naming it and its limit; the host process survives (run in a child);
* a state that is no longer finite ends the step with fmi2Error and one log line saying what diverged and
  when, never fmi2OK with NaN outputs (density 1e6, and a long run above flutter);
* fmi2SetDebugLogging filters by the declared categories (§2.1.5); an unknown category is fmi2Error;
  Discard messages stay silent with logging off;
* fmi2GetFMUstate is accepted in the Error state (the table of §4.2.4).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import report
from dwt_reference import LogCapture
from fmu_family import family_fmu, family_info
from test_fmu_family import Slave

# fmpy's status codes
OK, DISCARD, ERROR = 0, 2, 3


def _errors(log: LogCapture) -> list[str]:
    return [r.message for r in log.records if r.status >= ERROR]


# ---- parameters that size memory ----------------------------------------------------------------------

_CHILD = textwrap.dedent(
    """
    import json, sys
    sys.path.insert(0, {tests!r})
    from fmpy.fmi1 import FMICallException
    from dwt_reference import LogCapture
    from test_fmu_family import Slave

    log = LogCapture()
    s = Slave("DwtLoop", instance="big-delay", log=log)
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    status = 0
    try:
        s.set(delay_s={value!r})
        s.fmu.exitInitializationMode()
        s.step({h!r}, 3)
    except FMICallException as e:
        status = e.status
    print(json.dumps({{"status": status, "records": [[r.status, r.category, r.message] for r in log.records]}}))
    """
)


@pytest.mark.parametrize("value,written", [(1e6, "delay_s = 1000000:"), (1e300, "delay_s = 1e300:")])
def test_a_delay_beyond_its_bound_is_an_error_naming_it_and_the_host_survives(value, written):
    """delay_s = 1e6 s once asked for ~320 GB and aborted the host; 1e300 s wrapped the buffer length to 0
    and turned the first step Fatal. Both must be fmi2Error at the parameter, naming it and its max."""
    from pathlib import Path

    md_max = next(v.max for v in Slave("DwtLoop", instance="md").md.modelVariables if v.name == "delay_s")
    assert md_max is not None and float(md_max) == 1.0, "delay_s declares its max"
    code = _CHILD.format(tests=str(Path(__file__).parent), value=value, h=family_info()["step_s"])
    child = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert child.returncode == 0, f"the host process died ({child.returncode}):\n{child.stderr[-2000:]}"
    out = json.loads(child.stdout.strip().splitlines()[-1])
    assert out["status"] == ERROR, out
    errors = [m for s, _, m in out["records"] if s >= ERROR]
    assert len(errors) == 1, errors
    msg = errors[0]
    assert written in msg and "must be <= 1 (the declared max)" in msg, msg


def test_a_delay_line_over_the_memory_budget_is_refused_at_exit_initialization():
    """The declared max fits any sane budget; with DWT_MEMORY_LIMIT_MB (the CLI's limit, src/limits.rs) at
    0.1 MiB the 1 s delay line (640 kB with its FMU-state copy) does not, and exitInitializationMode says so."""
    import os
    from pathlib import Path

    code = _CHILD.format(tests=str(Path(__file__).parent), value=1.0, h=family_info()["step_s"])
    env = dict(os.environ, DWT_MEMORY_LIMIT_MB="0.1")
    child = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert child.returncode == 0, child.stderr[-2000:]
    out = json.loads(child.stdout.strip().splitlines()[-1])
    assert out["status"] == ERROR, out
    errors = [m for st, _, m in out["records"] if st >= ERROR]
    assert len(errors) == 1, errors
    msg = errors[0]
    assert msg.startswith("fmi2ExitInitializationMode: delay_s = 1 s: the delay line would hold 6.4e5 bytes"), msg
    assert "over the 0.1 MiB limit (DWT_MEMORY_LIMIT_MB)" in msg, msg


def test_fmpy_simulate_with_a_huge_delay_fails_cleanly(scratch):
    """The issue's command line: `fmpy simulate DwtLoop.fmu --start-values delay_s 1e6` must end with an
    error naming the parameter, not a SIGABRT (exit code 134)."""
    fmu = family_fmu("DwtLoop")
    run = subprocess.run(
        [sys.executable, "-m", "fmpy", "simulate", str(fmu), "--start-values", "delay_s", "1e6",
         "--output-file", str(scratch / "huge-delay.csv")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode not in (134, -6), run.stderr[-2000:]
    assert run.returncode != 0
    assert "delay_s" in run.stdout + run.stderr, run.stdout[-2000:] + run.stderr[-2000:]


# ---- non-finite states end the step with Error ---------------------------------------------------------


def _rust(x: float) -> str:
    """A float as Rust's Display writes it (shortest round trip, no ".0")."""
    return str(int(x)) if x == int(x) else repr(x)


def _run_until_error(s: Slave, h: float, n: int) -> tuple[int, float]:
    """Steps of h until one fails: its index and the time it ended at (-1 if n passed). Every output read
    after each good step is finite."""
    outs = s.outputs()
    for k in range(n):
        try:
            s.step(h)
        except FMICallException as e:
            assert e.status == ERROR, f"step {k}: status {e.status}"
            return k, s.t + h
        y = s.get(*outs)
        assert all(math.isfinite(v) for v in y), f"step {k} returned OK with non-finite outputs"
    return -1, s.t


def test_density_1e6_ends_the_step_with_an_error_saying_what_diverged():
    """With density 1e6 kg/m3 the outputs went NaN from the 8th 1 ms step while doStep said OK."""
    log = LogCapture()
    s = Slave("DwtLoop", instance="dense", log=log).init(density=1e6)
    k, t_end = _run_until_error(s, 1e-3, 200)
    assert k >= 0, "the loop never diverged at 1e6 kg/m3"
    errors = _errors(log)
    assert len(errors) == 1, errors
    assert "fmi2DoStep: the model diverged" in errors[0] and f"at t = {_rust(t_end)} s" in errors[0], errors[0]
    # the instance is in Error now: no more steps, reset recovers
    with pytest.raises(FMICallException):
        s.step(1e-3)
    s.fmu.reset()
    s.t = 0.0
    s.init()
    s.step(1e-3, 5)
    report(f"DwtLoop at density 1e6 kg/m3: {errors[0]}")
    s.free()


def test_a_long_run_above_flutter_stops_with_an_error_not_nan():
    """At 1.1 x the reference flutter speed growth_rate turned NaN at 54 s and every output by 105 s, all
    with fmi2OK. In 1 s steps the first step whose state is not finite must fail, naming it."""
    info = family_info()
    log = LogCapture()
    s = Slave("DwtLoop", instance="above", log=log).init(flow_velocity=1.1 * info["reference_flutter_speed_m_s"])
    k, t_end = _run_until_error(s, 1.0, 200)
    assert 0 <= k < 120, f"no error within 200 s (k = {k})"
    errors = _errors(log)
    assert len(errors) == 1 and "diverged" in errors[0], errors
    assert f"at t = {_rust(t_end)} s" in errors[0], errors[0]
    report(f"DwtLoop at 1.1 x the reference flutter speed, 1 s steps: {errors[0]}")
    s.fmu.freeInstance()


@pytest.mark.parametrize(
    "name,inputs,state",
    [
        # e = f_ref - f overflows to inf: the controller's state cannot stay finite
        ("DwtController", {"force_reference[1]": 1e308, "exciter_force[1]": -1e308}, "controller state["),
        # velocities near the largest double drive the lags through q-hat-dot past it
        ("DwtAero", {"point_velocity[1]": 1e308, "point_velocity[2]": -1e308, "density": 1e6}, "aero lag state["),
    ],
)
def test_the_split_fmus_end_a_diverging_step_with_an_error_too(name, inputs, state):
    log = LogCapture()
    s = Slave(name, instance=f"diverge-{name}", log=log).init()
    s.set(**inputs)
    k, t_end = _run_until_error(s, family_info()["step_s"], 100)
    assert k >= 0, f"{name} never diverged"
    errors = _errors(log)
    assert len(errors) == 1 and f"the model diverged: {state}" in errors[0], errors
    assert f"at t = {_rust(t_end)} s" in errors[0], errors[0]
    s.fmu.freeInstance()


# ---- log categories ------------------------------------------------------------------------------------


def _bad_step(s: Slave):
    with pytest.raises(FMICallException) as e:
        s.fmu.doStep(s.t, -1.0)
    assert e.value.status == ERROR


def _fresh(s: Slave, log: LogCapture):
    s.fmu.reset()
    s.init()
    s.t = 0.0
    log.clear()


def test_debug_logging_filters_by_category():
    log = LogCapture()
    s = Slave("DwtController", instance="cats", log=log).init()  # loggingOn = false
    h = family_info()["step_s"]
    # logging off: errors still reach the logger (as in the Reference FMUs), calls and Discard do not
    s.step(h)
    assert log.records == [], log.text()
    with pytest.raises(FMICallException) as e:
        s.fmu.getStatus(0)
    assert e.value.status == DISCARD and log.records == [], log.text()
    _bad_step(s)
    assert [r.category for r in log.records] == ["logStatusError"], log.text()

    # only the errors: a good step logs nothing, a bad one its error
    _fresh(s, log)
    s.fmu.setDebugLogging(True, ["logStatusError"])
    log.clear()
    s.step(h)
    assert log.records == [], log.text()
    _bad_step(s)
    assert [r.category for r in log.records] == ["logStatusError"], log.text()

    # only the call trace: each call once, the error of a bad step not
    _fresh(s, log)
    s.fmu.setDebugLogging(True, ["logCalls"])
    log.clear()
    s.step(h)
    assert [(r.category, r.message) for r in log.records] == [("logCalls", "fmi2DoStep")], log.text()
    log.clear()
    _bad_step(s)
    assert {r.category for r in log.records} == {"logCalls"}, log.text()

    # Discard only when its category is on
    _fresh(s, log)
    s.fmu.setDebugLogging(True, ["logStatusDiscard"])
    log.clear()
    with pytest.raises(FMICallException):
        s.fmu.getStatus(0)
    assert [r.category for r in log.records] == ["logStatusDiscard"], log.text()

    # switching one category off leaves the others on
    _fresh(s, log)
    s.fmu.setDebugLogging(True, [])
    s.fmu.setDebugLogging(False, ["logCalls"])
    log.clear()
    s.step(h)
    assert log.records == [], log.text()
    _bad_step(s)
    assert [r.category for r in log.records] == ["logStatusError"], log.text()

    # everything off: not even errors
    _fresh(s, log)
    s.fmu.setDebugLogging(False, [])
    log.clear()
    _bad_step(s)
    assert log.records == [], log.text()
    s.fmu.freeInstance()


def test_an_unknown_log_category_is_an_error_naming_it():
    log = LogCapture()
    s = Slave("DwtAero", instance="unknown-cat", log=log).init()
    with pytest.raises(FMICallException) as e:
        s.fmu.setDebugLogging(True, ["logCalls", "logEverything"])
    assert e.value.status == ERROR
    errors = _errors(log)
    assert len(errors) == 1 and '"logEverything"' in errors[0] and "logStatusError" in errors[0], errors
    # nothing changed: the call trace is still off
    s.fmu.reset()
    log.clear()
    s.init()
    s.step(family_info()["step_s"])
    assert log.records == [], log.text()
    s.fmu.freeInstance()


# ---- the Error state -------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["DwtRig", "DwtLoop"])
def test_get_fmu_state_in_the_error_state(name):
    """The issue's repro: doStep 1.5e-4 s (not a whole number of loop steps), then getFMUstate."""
    log = LogCapture()
    s = Slave(name, instance=f"err-{name}", log=log).init()
    h = family_info()["step_s"]
    s.step(h, 3)
    y = s.get(*s.outputs())
    with pytest.raises(FMICallException) as e:
        s.fmu.doStep(s.t, 1.5 * h)
    assert e.value.status == ERROR
    state = s.fmu.getFMUstate()
    blob = s.fmu.serializeFMUstate(state)
    assert len(blob) > 0
    # a fresh instance restored from it holds the same values, and the Error state with them
    other = Slave(name, instance=f"err2-{name}").init()
    other.fmu.setFMUstate(other.fmu.deSerializeFMUstate(blob))
    assert np.array_equal(other.get(*other.outputs()), y)
    with pytest.raises(FMICallException):
        other.fmu.doStep(s.t, h)
    other.fmu.freeInstance()
    s.fmu.freeFMUstate(state)
    s.fmu.freeInstance()


@pytest.mark.parametrize(
    "name,bound", [("delay_s", "max"), ("band_limit_hz", "max"), ("damping_window_s", "min"), ("damping_window_s", "max")]
)
def test_the_declared_bounds_of_the_loop_are_accepted_and_run(name, bound):
    """A master may take a declared bound at its word: DwtLoop at that value initializes and steps."""
    probe = Slave("DwtLoop", instance="bounds-md")
    var = probe.vars[name]
    value = float(getattr(var, bound))
    probe.fmu.freeInstance()
    s = Slave("DwtLoop", instance=f"bound-{name}").init(**{name: value})
    assert s.get(name) == [value]
    k, _ = _run_until_error(s, 1e-3, 20)
    assert k == -1, f"{name} = {value} failed at step {k}"
    # one step past the bound is refused at the parameter, naming it
    log = LogCapture()
    t = Slave("DwtLoop", instance=f"past-{name}", log=log)
    t.fmu.setupExperiment(startTime=0.0)
    t.fmu.enterInitializationMode()
    past = np.nextafter(value, np.inf if bound == "max" else -np.inf)
    with pytest.raises(FMICallException):
        t.set(**{name: past})
    assert any(name in m and f"declared {bound}" in m for m in _errors(log)), log.text()
    t.fmu.freeInstance()
    s.free()
