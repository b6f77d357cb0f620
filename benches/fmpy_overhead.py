"""What one fmpy-driven doStep cycle of DwtLoop costs, and how much of it is Python.

Same work on both sides, one run: 1 s of the paper plate's loop at its 10 kHz step (10 000 loop steps)
  (a) in one fmi2DoStep of 1 s: the loop's own cost per step (Rust, no Python per step);
  (b) in 10 000 fmpy cycles of one step each, as a master drives it: setReal(flow_velocity),
      doStep, getReal of the point displacements and force references.
Both runs start from the same pluck at the same speed and must end in the same state (checked), so the
difference per step is the cost of crossing into Python and back.

    .venv/bin/python benches/fmpy_overhead.py [FAMILY_DIR]

FAMILY_DIR defaults to target/fmu/family/paper-plate (scripts/test.sh builds it; or `dwt fmu paper-plate -o DIR`).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

root = Path(__file__).resolve().parent.parent
fam = Path(sys.argv[1]) if len(sys.argv) > 1 else root / "target" / "fmu" / "family" / "paper-plate"
info = json.loads((fam / "family.json").read_text())
path = str(fam / "DwtLoop.fmu")
md = read_model_description(path)
unzip = extract(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
j = len(info["points"])
outs = [vr[f"point_displacement[{i}]"] for i in range(1, j + 1)] + [vr[f"force_reference[{i}]"] for i in range(1, j + 1)]
h = info["step_s"]
n = int(round(1.0 / h))
v = 0.9 * info["reference_flutter_speed_m_s"]


def instance(name):
    f = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    f.instantiate()
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    f.setReal([vr["flow_velocity"]], [v])
    f.exitInitializationMode()
    return f


best_a = best_b = float("inf")
for rep in range(3):
    a = instance(f"a{rep}")
    t0 = time.perf_counter()
    a.doStep(0.0, n * h)
    ya = a.getReal(outs)
    best_a = min(best_a, time.perf_counter() - t0)
    b = instance(f"b{rep}")
    vref, t = [vr["flow_velocity"]], 0.0
    t0 = time.perf_counter()
    for k in range(n):
        b.setReal(vref, [v])
        b.doStep(t, h)
        yb = b.getReal(outs)
        t = (k + 1) * h
    best_b = min(best_b, time.perf_counter() - t0)
    assert max(abs(x - y) for x, y in zip(ya, yb)) <= 1e-12 * max(abs(x) for x in ya), (ya, yb)
    for f in (a, b):
        f.terminate()
        f.freeInstance()

per_step_a = best_a / n * 1e6
per_step_b = best_b / n * 1e6
print(f"DwtLoop, {n} loop steps of {h} s (best of 3):")
print(f"  one doStep of 1 s:        {per_step_a:7.2f} us per loop step ({1.0 / best_a:6.0f}x faster than real time)")
print(f"  fmpy cycle per step:      {per_step_b:7.2f} us (setReal + doStep + getReal of {len(outs)} outputs; {1.0 / best_b:5.0f}x real time)")
print(f"  Python side of the cycle: {per_step_b - per_step_a:7.2f} us = {100 * (1 - per_step_a / per_step_b):.0f} % of it; ratio {per_step_b / per_step_a:.1f}")
