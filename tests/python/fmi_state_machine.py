"""An independent model of the FMI 2.0 co-simulation state machine as our FMUs document it, and a seeded
random walk that drives an FMU through it and checks every status against the model (used by the
robustness tests of DwtRig and of the FMU family)."""

from __future__ import annotations

import numpy as np
from fmpy.fmi1 import FMICallException

# In which states each call is legal, and where it leads.
LIVE = {"instantiated", "init", "stepComplete", "terminated", "error"}
_LEGAL = [
    ("setupExperiment", {"instantiated"}),
    ("enterInit", {"instantiated"}),
    ("exitInit", {"init"}),
    ("doStep", {"stepComplete"}),
    ("terminate", {"stepComplete"}),
    ("reset", LIVE),
    ("getReal", {"init", "stepComplete", "terminated", "error"}),
    ("setInput", {"instantiated", "init", "stepComplete"}),
    # FMI 2.0 §4.2.4: a state can be taken in Error too (restoring it puts the instance back in Error)
    ("getFMUstate", LIVE),
    ("setFMUstate", LIVE),
]
# Calls that fail in every state (bad values), each placed after the legal call it spoils.
_FAILING = {"doStep": "badStep", "setInput": "setNaN"}
WEIGHT = {"doStep": 8.0, "getReal": 2.0, "setInput": 2.0, "reset": 0.3, "getFMUstate": 0.3, "setFMUstate": 0.5, "setNaN": 0.2, "badStep": 0.2}
NEXT = {"enterInit": "init", "exitInit": "stepComplete", "terminate": "terminated", "reset": "instantiated"}


def legal_table(with_failing: bool) -> dict[str, set[str]]:
    """The calls of a walk, in draw order, with the states each is legal in (none for a failing call)."""
    table = {}
    for call, states in _LEGAL:
        table[call] = states
        if with_failing and call in _FAILING:
            table[_FAILING[call]] = set()
    return table


def walk(fmu, log, rng, n_calls: int, h: float, actions: dict, check_refusal, with_failing: bool = False) -> dict:
    """`n_calls` draws, mostly legal ones (to get deep into the machine), one in five from all calls.

    `actions` gives the model-specific calls ("getReal", "setInput" and, with failing calls, "setNaN");
    every call must return fmi2OK when the model says it is legal and fmi2Error otherwise, and
    `check_refusal(where, log)` asserts what a refused call logged. Returns the legal calls made, by kind.
    """
    table = legal_table(with_failing)
    calls = list(table)
    state, t, stored = "instantiated", 0.0, None  # stored: (handle, state, time)
    counts: dict[str, int] = {}
    for n in range(n_calls):
        pool = calls if rng.random() < 0.2 else [c for c in calls if state in table[c]]
        w = np.array([WEIGHT.get(c, 1.0) for c in pool])
        call = pool[rng.choice(len(pool), p=w / w.sum())]
        if call == "setFMUstate" and stored is None:
            continue
        legal = state in table[call]
        log.clear()
        try:
            if call == "setupExperiment":
                fmu.setupExperiment(startTime=0.0)
            elif call == "enterInit":
                fmu.enterInitializationMode()
            elif call == "exitInit":
                fmu.exitInitializationMode()
            elif call == "doStep":
                fmu.doStep(t, h)
            elif call == "badStep":
                fmu.doStep(t, -h)
            elif call == "terminate":
                fmu.terminate()
            elif call == "reset":
                fmu.reset()
            elif call == "getFMUstate":
                handle = fmu.getFMUstate()
            elif call == "setFMUstate":
                fmu.setFMUstate(stored[0])
            else:
                actions[call]()
            status = 0
        except FMICallException as e:
            status = e.status
        where = f"call {n}: {call} in {state}"
        assert status == (0 if legal else 3), f"{where}: status {status}\n{log.text()}"
        if not legal:
            check_refusal(where, log)
            state = "error"
            continue
        if call in NEXT:
            state = NEXT[call]
        if call == "reset":
            t = 0.0
        elif call == "doStep":
            t += h
        elif call == "getFMUstate":
            if stored is not None:
                fmu.freeFMUstate(stored[0])
            stored = (handle, state, t)
        elif call == "setFMUstate":
            _, state, t = stored
        counts[call] = counts.get(call, 0) + 1
    return counts
