"""DwtRig + DwtAero + DwtController in an fmu-manipulation-toolbox 2.0 container (issue 12), built in the
test with `fmucontainer` from a JSON description with family.json's links (no delay), run with fmpy, and
compared with the Python master.

How the container steps (fmu_manipulation_toolbox container.c, and measured here): it never reads an
output between setting an input and stepping, so it cannot run the contract's Gauss-Seidel order.
- default ("parallel") mode: every FMU gets its inputs from the container's copies, all step, then all
  outputs are copied: a Jacobi scheme. DwtRig has no feed-through, so its outputs reach DwtAero without
  lag, but force_reference reaches the controller one step late and amplifier_voltage the rig one more
  step late (exciter_force: one step). The links add these whole-step lags, nothing else.
- "sequential" mode: each FMU in turn sets its inputs, steps, gives its outputs; the aero and the
  controller then step with the inputs of the end of the step.
- initialisation: the FMUs leave initialisation in link order (the loop is cut before DwtRig) and
  their outputs are propagated, so the first step starts from one Gauss-Seidel pass at t = 0.
The master reproduces both schemes exactly (scheme="jacobi"/"sequential", jacobi_start="propagate"), so
the container must match it to round-off; we also report how far it is from the contract's order.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dwt_reference as ref
from conftest import report
from fmu_family import family_dir, family_info

sys.path.insert(0, str(ref.REPO_ROOT / "examples" / "python"))
from dwt_master import LOOP3, Master, Unit, rel_rms_error  # noqa: E402

CASE = "paper-plate"
STOP_S = 2.0
OUTPUTS = {"point_displacement": "DwtRig", "force_reference": "DwtAero",
           "amplifier_voltage": "DwtController", "exciter_force": "DwtRig"}


def build_container(tmp: Path, fam: dict, sequential: bool) -> Path:
    """fmucontainer -container desc.json -fmu-directory tmp: the container of the three FMUs."""
    for name in LOOP3:
        shutil.copy(family_dir(CASE) / f"{name}.fmu", tmp / f"{name}.fmu")
    j = len(fam["points"])
    desc = {
        "name": "DwtContainer.fmu", "step_size": fam["step_s"], "mt": False, "sequential": sequential,
        # only what we ask for: no auto links (same names!), inputs or outputs
        "auto_link": False, "auto_input": False, "auto_output": False,
        "fmu": [f"{n}.fmu" for n in LOOP3],  # the contract's order (the order the sequential mode steps)
        "link": [[f"{a}.fmu", av, f"{b}.fmu", bv] for a, av, b, bv in fam["connections"]],
        "input": [["flow_velocity", "DwtAero.fmu", "flow_velocity"]],
        "output": [[f"{fmu}.fmu", f"{k}[{i}]", f"{k}[{i}]"] for k, fmu in OUTPUTS.items() for i in range(1, j + 1)],
    }
    (tmp / "desc.json").write_text(json.dumps(desc, indent=1))
    exe = Path(sys.executable).parent / "fmucontainer"
    p = subprocess.run([str(exe), "-container", "desc.json", "-fmu-directory", str(tmp)], cwd=tmp,
                       capture_output=True, text=True)
    out = tmp / "DwtContainer.fmu"
    assert p.returncode == 0 and out.is_file(), f"fmucontainer failed:\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}"
    return out


def run_container(path: Path, unzip: Path, v: float, h: float, n: int, outs: list[str]) -> np.ndarray:
    """Outputs at t_k (read before the step from t_k), as the master records them."""
    u = Unit(path, unzip)
    fmu = u.start({"flow_velocity": v})
    vr = u.vrs(outs)
    y = np.empty((n, len(outs)))
    try:
        for k in range(n):
            y[k] = fmu.getReal(vr)
            fmu.doStep(k * h, h)
        fmu.terminate()
    finally:
        fmu.freeInstance()
    return y


def by_kind(err: dict) -> str:
    """'kind worst-error' for each output kind, to show where the scheme's lags show."""
    kinds = dict.fromkeys(n.split("[")[0] for n in err)
    return ", ".join(f"{k} {max(e for n, e in err.items() if n.startswith(k + '[')):.1e}" for k in kinds)


@pytest.fixture(scope="module")
def fam():
    return family_info(CASE)


@pytest.mark.parametrize("mode", ["parallel", "sequential"])
def test_container_matches_master(fam, tmp_path, mode):
    h = fam["step_s"]
    n = int(round(STOP_S / h))
    v = 0.95 * fam["controlled_loop_flutter_speed_m_s"]
    j = len(fam["points"])
    outs = [f"{k}[{i}]" for k in OUTPUTS for i in range(1, j + 1)]
    (tmp_path / "build").mkdir()
    fmu = build_container(tmp_path / "build", fam, sequential=(mode == "sequential"))
    y = run_container(fmu, tmp_path / "unzip", v, h, n, outs)
    with Master(family_dir(CASE), unzip_root=tmp_path / "master") as m:
        same = m.run(v, STOP_S, outs, scheme="jacobi" if mode == "parallel" else "sequential",
                     jacobi_start="propagate")
        gs = m.run(v, STOP_S, outs)
    err = {o: rel_rms_error(y[:, k], same[o]) for k, o in enumerate(outs)}
    err_gs = {o: rel_rms_error(y[:, k], gs[o]) for k, o in enumerate(outs)}
    w = max(err.items(), key=lambda x: x[1])
    report(f"container ({mode}) at {v:.2f} m/s, h = {h}: worst RMS error vs master in the same scheme "
           f"{w[1]:.2e} ({w[0]}); vs master in the contract's Gauss-Seidel order: " + by_kind(err_gs))
    # The same scheme on the same FMUs: round-off only. 1e-6 is far below 1 % and far above round-off.
    assert w[1] < 1e-6, f"container ({mode}) differs from the master in its own scheme by {w[1]:.2e} RMS ({w[0]})"
