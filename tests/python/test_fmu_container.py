"""DwtRig + DwtAero + DwtController in an fmu-manipulation-toolbox 2.0 container (issues 12, 20), built
in the test with `fmucontainer` from a JSON description with family.json's links (no delay), run with
fmpy, and compared with DwtLoop and with the Python master.

How the container steps (fmu_manipulation_toolbox container.c, and measured here): it never reads an
output between setting an input and stepping.
- default ("parallel") mode: every FMU gets its inputs from the container's copies, all step, then all
  outputs are copied: a Jacobi scheme. DwtRig has no feed-through, and DwtAero and DwtController publish
  at the end of a step (a one-step latency), so this is DwtLoop's own timing: it must reproduce DwtLoop
  to round-off, on both cases.
- "sequential" mode: each FMU in turn sets its inputs, steps, gives its outputs; the aero and the
  controller then step with the rig's outputs of the end of the step. That is another loop, which the
  master's scheme="sequential" reproduces exactly.
- initialisation: the FMUs leave initialisation in link order and their outputs are propagated, so the
  first step gets the outputs at t = 0 (fmpy's SSP runner gives zeros; DwtAero and DwtController ignore
  their first step's inputs, so both give the same run).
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
from fmu_family import FAMILY_CASES, family_dir, family_info

sys.path.insert(0, str(ref.REPO_ROOT / "examples" / "python"))
from dwt_master import LOOP3, Master, Unit, rel_rms_error  # noqa: E402

CASE = "paper-plate"
STOP_S = 2.0
OUTPUTS = {"point_displacement": "DwtRig", "force_reference": "DwtAero",
           "amplifier_voltage": "DwtController", "exciter_force": "DwtRig"}


def build_container(tmp: Path, case: str, fam: dict, sequential: bool) -> Path:
    """fmucontainer -container desc.json -fmu-directory tmp: the container of the three FMUs."""
    for name in LOOP3:
        shutil.copy(family_dir(case) / f"{name}.fmu", tmp / f"{name}.fmu")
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


def container_run(case: str, tmp: Path, sequential: bool):
    fam = family_info(case)
    h = fam["step_s"]
    n = int(round(STOP_S / h))
    v = 0.95 * fam["controlled_loop_flutter_speed_m_s"]
    j = len(fam["points"])
    outs = [f"{k}[{i}]" for k in OUTPUTS for i in range(1, j + 1)]
    (tmp / "build").mkdir()
    fmu = build_container(tmp / "build", case, fam, sequential=sequential)
    return fam, v, outs, run_container(fmu, tmp / "unzip", v, h, n, outs)


@pytest.mark.parametrize("case", FAMILY_CASES)
def test_parallel_container_reproduces_dwtloop(case, tmp_path):
    fam, v, outs, y = container_run(case, tmp_path, sequential=False)
    with Master(family_dir(case), loop=True, unzip_root=tmp_path / "loop") as m:
        loop = m.run(v, STOP_S, outs)
    late = loop.kind("point_displacement")[-int(0.2 / fam["step_s"]):]
    assert np.sqrt(np.mean(late**2)) > 1e-9, f"{case}: DwtLoop's response died out"
    err = {o: rel_rms_error(y[:, k], loop[o]) for k, o in enumerate(outs)}
    report(f"{case}: container (parallel) at {v:.2f} m/s, h = {fam['step_s']}, {STOP_S} s vs DwtLoop: worst RMS "
           "error " + by_kind(err))
    bad = {o: e for o, e in err.items() if not e < 1e-9}
    assert not bad, f"{case}: the parallel container differs from DwtLoop by more than 1e-9 RMS: {bad}"


def test_sequential_container_matches_master(tmp_path):
    fam, v, outs, y = container_run(CASE, tmp_path, sequential=True)
    with Master(family_dir(CASE), unzip_root=tmp_path / "master") as m:
        same = m.run(v, STOP_S, outs, scheme="sequential")
    with Master(family_dir(CASE), loop=True, unzip_root=tmp_path / "loop") as m:
        loop = m.run(v, STOP_S, outs)
    err = {o: rel_rms_error(y[:, k], same[o]) for k, o in enumerate(outs)}
    err_loop = {o: rel_rms_error(y[:, k], loop[o]) for k, o in enumerate(outs)}
    w = max(err.items(), key=lambda x: x[1])
    report(f"container (sequential) at {v:.2f} m/s: worst RMS error vs master in the same scheme {w[1]:.2e} "
           f"({w[0]}); vs DwtLoop (another loop): " + by_kind(err_loop))
    # The same scheme on the same FMUs: round-off only.
    assert w[1] < 1e-9, f"container (sequential) differs from the master in its own scheme by {w[1]:.2e} RMS ({w[0]})"
