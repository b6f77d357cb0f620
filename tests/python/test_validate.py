"""Static checks of every built FMU and of the fmpy command line on them.

* fmpy.validate.validate_fmu finds no problem in any .fmu under DWT_FMU_DIR (recursively).
* `python -m fmpy simulate FMU --stop-time 0.05 --output-file X` exits 0 and writes a CSV with
  time and every output; with a constant 1 V on amplifier 1 (--input-file) the CSV equals the
  reference step response at every row.
* The shared library exports exactly the 34 FMI 2.0 functions (nm -D, and ctypes resolves each).
* modelDescription/DwtRig.xml in the repository is the one inside DWT_FMU_DIR/DwtRig.fmu.
* The interface matches the case file: one variable per role, value reference = 1-based position,
  fixed-parameter starts = the case's exciter parameters, output descriptions name the case's
  nodes, no output depends directly on an input (the rig has no feed-through, D = 0), and the
  values an instance reports in Initialization Mode before anything is set are the XML start
  values (fmpy never sets start values itself).
"""

import csv
import ctypes
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

import dwt_reference as ref
from dwt_reference import FMI2_FUNCTIONS, OUTPUT_KINDS, PARAM_NAMES

FMUS = sorted(ref.fmu_dir().rglob("*.fmu")) if ref.fmu_dir().is_dir() else []
CASES = list(ref.CASE_FMUS)


def fmu_id(p: Path) -> str:
    return str(p.relative_to(ref.fmu_dir()))


def test_fmus_were_built():
    assert FMUS, f"no .fmu under DWT_FMU_DIR={ref.fmu_dir()}"
    for case in CASES:
        assert ref.case_fmu(case) in FMUS, f"{ref.case_fmu(case)} missing"


@pytest.mark.parametrize("path", FMUS, ids=fmu_id)
def test_validate_fmu_finds_no_problem(path):
    assert validate_fmu(str(path)) == []


@pytest.mark.parametrize("path", FMUS, ids=fmu_id)
def test_exports_all_34_fmi2_functions(path, scratch):
    md = fmpy.read_model_description(str(path))
    so_name = f"binaries/linux64/{md.coSimulation.modelIdentifier}.so"
    with zipfile.ZipFile(path) as zf:
        assert so_name in zf.namelist()
        so = scratch / f"exports-{abs(hash(str(path)))}.so"
        so.write_bytes(zf.read(so_name))
    assert len(FMI2_FUNCTIONS) == 34 == len(set(FMI2_FUNCTIONS))
    if shutil.which("nm"):
        out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True).stdout
        exported = {line.split()[-1] for line in out.splitlines() if line.split() and line.split()[-1].startswith("fmi2")}
        kinds = {line.split()[-1]: line.split()[-2] for line in out.splitlines() if len(line.split()) >= 3}
        assert exported == set(FMI2_FUNCTIONS), (sorted(set(FMI2_FUNCTIONS) - exported), sorted(exported - set(FMI2_FUNCTIONS)))
        assert all(kinds[f] == "T" for f in FMI2_FUNCTIONS), {f: kinds[f] for f in FMI2_FUNCTIONS if kinds[f] != "T"}
    lib = ctypes.CDLL(str(so))
    missing = [f for f in FMI2_FUNCTIONS if not hasattr(lib, f)]
    assert missing == []
    lib.fmi2GetVersion.restype = ctypes.c_char_p
    lib.fmi2GetTypesPlatform.restype = ctypes.c_char_p
    assert lib.fmi2GetVersion() == b"2.0"
    assert lib.fmi2GetTypesPlatform() == b"default"


def test_checked_in_model_description_is_current():
    checked_in = ref.REPO_ROOT / "modelDescription" / "DwtRig.xml"
    with zipfile.ZipFile(ref.case_fmu("paper-plate")) as zf:
        built = zf.read("modelDescription.xml")
    assert checked_in.read_bytes() == built, (
        "modelDescription/DwtRig.xml is stale: regenerate it with "
        "`cargo fmu -o target/fmu --no-build --write-model-description`"
    )


@pytest.mark.parametrize("case", CASES)
def test_interface_matches_case(case, reference):
    r = reference(case)
    md = fmpy.read_model_description(str(ref.case_fmu(case)))
    j = r.n_exciters
    names = ["internal_step_s", "pluck_displacement_m"] + [f"amplifier_voltage[{i}]" for i in range(1, j + 1)]
    names += [f"{kind}[{i}]" for kind in OUTPUT_KINDS for i in range(1, j + 1)]
    names += [f"exciter[{i}].{p}" for i in range(1, j + 1) for p in PARAM_NAMES]
    assert [v.name for v in md.modelVariables] == names
    assert [v.valueReference for v in md.modelVariables] == list(range(1, len(names) + 1))
    by = {v.name: v for v in md.modelVariables}
    assert float(by["internal_step_s"].start) == r.internal_step_s
    assert (by["internal_step_s"].causality, by["internal_step_s"].variability) == ("parameter", "fixed")
    # the case's rig starts at rest (the loop family's rig starts from the loop's pluck)
    assert float(by["pluck_displacement_m"].start) == 0.0
    for i, e in enumerate(r.exciters, start=1):
        assert by[f"amplifier_voltage[{i}]"].causality == "input"
        assert float(by[f"amplifier_voltage[{i}]"].start) == 0.0
        for p in PARAM_NAMES:
            v = by[f"exciter[{i}].{p}"]
            assert (v.causality, v.variability) == ("parameter", "fixed")
            assert float(v.start) == e.params[p], (v.name, v.start, e.params[p])
        for kind in OUTPUT_KINDS:
            v = by[f"{kind}[{i}]"]
            assert v.causality == "output" and v.start is None
            assert f"node {e.node}, {e.component}" in v.description
    assert {o.variable.name for o in md.outputs} == {f"{k}[{i}]" for k in OUTPUT_KINDS for i in range(1, j + 1)}
    # y = C x: no output is fed through from an input (our reference has no D term either).
    assert all(o.dependencies == [] for o in md.outputs)
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert not md.coSimulation.canBeInstantiatedOnlyOncePerProcess


@pytest.mark.parametrize("case", CASES)
def test_instance_starts_at_xml_start_values(case, rig):
    inst = rig(case)
    # fmi2GetReal is first legal in Initialization Mode (FMI 2.0 CS state machine).
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    with_start = [v for v in inst.md.modelVariables if v.start is not None]
    values = inst.fmu.getReal([v.valueReference for v in with_start])
    assert values == [float(v.start) for v in with_start], [(v.name, v.start, x) for v, x in zip(with_start, values) if float(v.start) != x]
    assert inst.fmu.getVersion() == "2.0" and inst.fmu.getTypesPlatform() == "default"


def _fmpy(*args, cwd):
    return subprocess.run([sys.executable, "-m", "fmpy", *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=120)


def _read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def test_fmpy_entry_point_works(scratch):
    # The venv's `fmpy` script and `python -m fmpy` are the same program; tests use the latter.
    script = Path(sys.executable).parent / "fmpy"
    if not script.exists():
        pytest.skip(f"no fmpy entry point beside {sys.executable}")
    p = subprocess.run([str(script), "info", str(ref.case_fmu("paper-plate"))], capture_output=True, text=True, cwd=scratch, timeout=60)
    assert p.returncode == 0, p.stderr
    assert "DwtRig" in p.stdout and "exciter_force[4]" in p.stdout


@pytest.mark.parametrize("case", CASES)
def test_fmpy_simulate_cli(case, reference, scratch):
    fmu = ref.case_fmu(case)
    md = fmpy.read_model_description(str(fmu))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    r = reference(case)

    out = scratch / f"sim-{case}.csv"
    p = _fmpy("simulate", fmu, "--stop-time", "0.05", "--output-file", out, cwd=scratch)
    assert p.returncode == 0, p.stdout + p.stderr
    header, data = _read_csv(out)
    assert header == ["time"] + outputs
    # fmpy steps the default experiment's 1 ms: t = 0, 0.001, ..., 0.05
    step = float(md.defaultExperiment.stepSize)
    np.testing.assert_allclose(data[:, 0], np.arange(data.shape[0]) * step, atol=1e-12)
    assert data[-1, 0] == pytest.approx(0.05)
    assert np.all(data[:, 1:] == 0.0), "no input, no motion"

    # 1 V held on amplifier 1 from t = 0: the step response of the reference at every row.
    inp = scratch / f"in-{case}.csv"
    inp.write_text('"time","amplifier_voltage[1]"\n0,1\n1,1\n')
    out2 = scratch / f"sim1-{case}.csv"
    p = _fmpy("simulate", fmu, "--stop-time", "0.05", "--input-file", inp, "--output-file", out2, cwd=scratch)
    assert p.returncode == 0, p.stdout + p.stderr
    header, data = _read_csv(out2)
    volts = np.zeros(r.n_exciters)
    volts[0] = 1.0
    expected = r.step_response(data[:, 0], volts)
    for kind in OUTPUT_KINDS:
        for i in range(r.n_exciters):
            col = data[:, header.index(f"{kind}[{i + 1}]")]
            want = expected[kind][:, i]
            assert np.max(np.abs(col - want)) <= 1e-6 * np.max(np.abs(want)), (kind, i + 1)
    # sanity of the physics: 1 V gives the driven coil a current near G_V V / R early on
    assert 0.5 < data[-1, header.index("coil_current[1]")] < 1.0 / 0.52 * 1.1
