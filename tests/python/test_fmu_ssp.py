"""DwtSystem.ssp (issue 12) read and run by fmpy 0.3.32's SSP support.

- read_ssd(validate=True) accepts it and the SSP 1.0 schema finds 0 problems;
- it wires exactly family.json's connections, every component input is connected (fmpy silently
  re-uses the previous connection's source for an unconnected input: SSP_NOTES.md) and each connector's
  kind is its FMU variable's causality;
- fmpy.ssp.simulation.simulate_ssp runs it at step_s below flutter and reproduces DwtLoop (issue 20).

What simulate_ssp does (fmpy/ssp/simulation.py, see SSP_NOTES.md): the step is only its step_size
argument (default stop_time / 100; nothing in the .ssd is read for it); the start values only come from
its parameter_set argument (ParameterBindings in the .ssd are parsed and ignored); every connector starts
at 0.0 (the FMUs' outputs after initialization are never passed on); and it is a Jacobi scheme (all
components step with the previous exchange's values, outputs are read after doStep, never after a set).
It has no connection delays. DwtAero and DwtController publish at the end of a step (a one-step latency)
and ignore the inputs of their first step, and DwtLoop runs that timing by default, so this conforming
master must give DwtLoop's run to round-off.
"""

from __future__ import annotations

import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

import dwt_reference as ref
from conftest import report
from fmu_family import FAMILY_CASES, family_dir, family_info

sys.path.insert(0, str(ref.REPO_ROOT / "examples" / "python"))
from dwt_master import LOOP3, Master, rel_rms_error  # noqa: E402

STOP_S = 2.0
KINDS = ("point_displacement", "force_reference", "amplifier_voltage", "exciter_force")


@pytest.fixture(scope="module", params=FAMILY_CASES)
def case(request):
    return request.param


@pytest.fixture(scope="module")
def ssp(case):
    path = family_dir(case) / "DwtSystem.ssp"
    if not path.is_file():
        pytest.fail(f"{path} missing: `dwt fmu {case}` writes it")
    return path


def by_kind(err: dict) -> str:
    """'kind worst-error' for each output kind, to show where the scheme's lags show."""
    kinds = dict.fromkeys(n.split("[")[0] for n in err)
    return ", ".join(f"{k} {max(e for n, e in err.items() if n.startswith(k + '[')):.1e}" for k in kinds)


@pytest.fixture(scope="module")
def fam(case):
    return family_info(case)


def test_ssd_valid(ssp):
    from fmpy.ssp.ssd import read_ssd

    # the same schema read_ssd validates with, to count the problems instead of stopping at the first
    schema = etree.XMLSchema(file=str(Path(read_ssd.__code__.co_filename).parent / "schema" /
                                      "SystemStructureDescription.xsd"))
    with zipfile.ZipFile(ssp) as z:
        root = etree.fromstring(z.read("SystemStructure.ssd"))
        names = set(z.namelist())
    ok = schema.validate(root)
    problems = [f"line {e.line}: {e.message}" for e in schema.error_log]
    report(f"{ssp.parent.name}/DwtSystem.ssp: {len(problems)} SSP 1.0 schema problems")
    assert ok and not problems, "SystemStructure.ssd fails fmpy's SSP 1.0 schema:\n" + "\n".join(problems)
    ssd = read_ssd(str(ssp), validate=True)  # raises on any problem
    comps = {c.name: c for c in ssd.system.elements}
    assert set(comps) == set(LOOP3), f"components {sorted(comps)}, expected {LOOP3}"
    for c in comps.values():
        assert c.source in names, f"{c.name}: source {c.source} is not in the SSP"


def test_ssd_wiring(ssp, fam, tmp_path):
    from fmpy import read_model_description
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(ssp), validate=True)
    all_ = [(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections]
    assert len(all_) == len(set(all_)), "duplicate connections in the .ssd"
    # family.json lists the FMU-to-FMU links; connections to system connectors (None) are the boundary
    got = {c for c in all_ if c[0] is not None and c[2] is not None}
    boundary = sorted(set(all_) - got, key=str)
    want = {tuple(c) for c in fam["connections"]}
    report(f"{ssp.parent.name}/DwtSystem.ssp: {len(got)} FMU-to-FMU connections (family.json: {len(want)}), "
           f"{len(boundary)} to system connectors")
    assert got == want, (f"the .ssd wires {sorted(got - want)} that family.json does not, "
                         f"and misses {sorted(want - got)}")
    for comp in ssd.system.elements:
        with zipfile.ZipFile(ssp) as z:
            fmu = z.extract(comp.source, tmp_path)
        md = read_model_description(fmu)
        causality = {v.name: v.causality for v in md.modelVariables}
        for con in comp.connectors:
            assert con.name in causality, f"{comp.name}: connector {con.name} is no variable of the FMU"
            assert con.kind == causality[con.name], (
                f"{comp.name}.{con.name}: connector kind {con.kind}, FMU causality {causality[con.name]}")
            if con.kind == "input":
                fed = [c for c in ssd.system.connections if c.endElement == comp.name and c.endConnector == con.name]
                assert len(fed) == 1, (
                    f"{comp.name}.{con.name} is an input connector with {len(fed)} connections: fmpy needs exactly one "
                    "(an unconnected one silently takes the previous input's source)")


def test_simulate_ssp_reproduces_dwtloop(ssp, fam, tmp_path):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    h = fam["step_s"]
    v = 0.95 * fam["controlled_loop_flutter_speed_m_s"]
    ssd = read_ssd(str(ssp), validate=True)
    # flow_velocity: through a system input connector if the .ssd has one, else as DwtAero's start value
    sys_in = {c.endConnector: c.startConnector for c in ssd.system.connections
              if c.startElement is None and c.endElement == "DwtAero"}
    kwargs = {}
    if "flow_velocity" in sys_in:
        kwargs["input"] = {sys_in["flow_velocity"]: lambda t: v}
    else:
        kwargs["parameter_set"] = ParameterSet(parameters=[
            Parameter(name="DwtAero.flow_velocity", type="Real", value=repr(v))])
    res = simulate_ssp(str(ssp), stop_time=STOP_S, step_size=h, **kwargs)
    j = len(fam["points"])
    cols = {f"{k}[{i}]": f"{fmu}.{k}[{i}]" for k, fmu in
            zip(KINDS, ("DwtRig", "DwtAero", "DwtController", "DwtRig")) for i in range(1, j + 1)}
    missing = [c for c in cols.values() if c not in res.dtype.names]
    assert not missing, f"simulate_ssp gives no {missing} (connectors of the .ssd?)"
    # fmpy's row i holds the values read after the step from t_i, i.e. at t_{i+1}
    n = int(round(STOP_S / h))
    assert len(res) in (n, n + 1), f"simulate_ssp made {len(res)} steps of {h} s to {STOP_S} s"
    assert abs(res["time"][1] - res["time"][0] - h) < 1e-12, "simulate_ssp did not use step_size"
    with Master(ssp.parent, loop=True, unzip_root=tmp_path) as m:
        loop = m.run(v, STOP_S, list(cols))
    late = loop.kind("point_displacement")[-int(0.2 / h):]
    assert np.sqrt(np.mean(late**2)) > 1e-9, "DwtLoop's response died out: the comparison would be empty"
    err = {name: rel_rms_error(res[col][: n - 1], loop[name][1:]) for name, col in cols.items()}
    report(f"{ssp.parent.name}: simulate_ssp at {v:.2f} m/s, h = {h}, {STOP_S} s vs DwtLoop: worst RMS error "
           + by_kind(err))
    bad = {k: e for k, e in err.items() if not e < 1e-9}
    assert not bad, f"simulate_ssp differs from DwtLoop by more than 1e-9 RMS: {bad}"


def test_fmpy_ignores_parameter_bindings(ssp, fam, tmp_path):
    """Pins down a limit of fmpy 0.3.32 reported to the lead: simulate_ssp never applies an .ssd's
    ParameterBindings (only its parameter_set argument). A binding of DwtAero.flow_velocity
    changes nothing against the same file without it; the argument does change the run."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    ssv = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}
    if any(c.endElement == "DwtAero" and c.endConnector == "flow_velocity"
           for c in read_ssd(str(ssp), validate=True).system.connections):
        pytest.skip("flow_velocity is fed by a connection here: a binding could not show through")
    with zipfile.ZipFile(ssp) as z:
        root = etree.fromstring(z.read("SystemStructure.ssd"))
        files = {n: z.read(n) for n in z.namelist() if n != "SystemStructure.ssd"}
    v = 0.5 * fam["controlled_loop_flutter_speed_m_s"]  # binding and argument far from DwtAero's start value
    aero = root.find(".//ssd:Component[@name='DwtAero']", ns)
    for old in aero.findall("ssd:ParameterBindings", ns):
        aero.remove(old)
    pb = etree.fromstring(
        f'<ssd:ParameterBindings xmlns:ssd="{ns["ssd"]}" xmlns:ssv="{ssv}"><ssd:ParameterBinding>'
        '<ssd:ParameterValues><ssv:ParameterSet version="1.0" name="slow"><ssv:Parameters>'
        f'<ssv:Parameter name="flow_velocity"><ssv:Real value="{0.25 * v!r}"/></ssv:Parameter>'
        '</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>')
    # TElement's order: Connectors, ElementGeometry, ParameterBindings
    after = [e for e in aero if etree.QName(e).localname in ("Connectors", "ElementGeometry")]
    aero.insert(aero.index(after[-1]) + 1 if after else 0, pb)
    bound = tmp_path / "bound.ssp"
    with zipfile.ZipFile(bound, "w") as z:
        z.writestr("SystemStructure.ssd", etree.tostring(root, xml_declaration=True, encoding="UTF-8"))
        for n, data in files.items():
            z.writestr(n, data)
    # still valid SSP 1.0, and fmpy reads the binding (it just never applies it)
    aero_read = next(c for c in read_ssd(str(bound), validate=True).system.elements if c.name == "DwtAero")
    values = [p.value for b in aero_read.parameterBindings for ps in b.parameterValues for p in ps.parameters]
    assert values == [repr(0.25 * v)], f"the binding did not land in the .ssd: {values}"
    args = dict(stop_time=200 * fam["step_s"], step_size=fam["step_s"])
    col = "DwtAero.force_reference[1]"
    plain = simulate_ssp(str(ssp), **args)[col]
    with_binding = simulate_ssp(str(bound), **args)[col]
    with_argument = simulate_ssp(str(ssp), parameter_set=ParameterSet(parameters=[
        Parameter(name="DwtAero.flow_velocity", type="Real", value=repr(v))]), **args)[col]
    assert np.array_equal(plain, with_binding), "fmpy applied the .ssd's ParameterBinding (no longer ignored?)"
    assert not np.allclose(plain, with_argument), "the parameter_set argument had no effect on the aero force"
