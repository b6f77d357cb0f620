"""Drive DwtRig.fmu from Python with fmpy, as any FMI master would.

    .venv/bin/python examples/python/drive_rig.py target/fmu/DwtRig.fmu

Puts 2 V at 12 Hz on amplifier 1 for one second and prints the force each exciter applies to
the plate. The master holds the input over each communication step (zero-order hold), which is
what the FMU assumes; steps must be whole multiples of the FMU's internal_step_s.
"""

import math
import shutil
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def main(fmu_path: str) -> None:
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    n = sum(1 for v in md.modelVariables if v.name.startswith("amplifier_voltage["))
    unzipdir = extract(fmu_path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="rig")
    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        h = 1e-3
        forces = [vr[f"exciter_force[{i}]"] for i in range(1, n + 1)]
        t = 0.0
        for _ in range(1000):
            fmu.setReal([vr["amplifier_voltage[1]"]], [2.0 * math.sin(2 * math.pi * 12.0 * t)])
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            t += h
        print(f"t = {t:.3f} s, exciter forces [N]:",
              ", ".join(f"{f:+.3f}" for f in fmu.getReal(forces)))
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzipdir, ignore_errors=True)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "target/fmu/DwtRig.fmu")
