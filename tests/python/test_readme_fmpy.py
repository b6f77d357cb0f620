"""The README's two `fmpy simulate` lines of the tutorial print what the README quotes: DwtLoop.fmu of the
experimental plate (the family scripts/test.sh builds into DWT_FMU_DIR/family) starts at the quoted flow
velocity, and its own `growth_rate` output at the end of the default experiment has the quoted sign and
value below and above flutter (tests/it/readme_numbers.rs does the same for the `dwt` lines)."""

import re
from pathlib import Path

import fmpy
import pytest

README = (Path(__file__).resolve().parents[2] / "README.md").read_text()


def quoted(pattern: str) -> str:
    m = re.search(pattern, README)
    assert m, f"README no longer matches {pattern!r}"
    return m.group(1)


def test_fmpy_lines_print_the_quoted_growth_rates(fmu_dir):
    fmu = fmu_dir / "family" / "experimental-plate" / "DwtLoop.fmu"
    if not fmu.is_file():
        pytest.fail(f"{fmu} missing: build the FMUs first (scripts/test.sh does)")
    start = quoted(r"--output-file below\.csv +# ([\d.]+) m/s: decays")
    below = quoted(r"# [\d.]+ m/s: decays \(growth rate ([-+\d.]+) 1/s\)")
    v_above = quoted(r"--start-values flow_velocity (\d+) --output-file above\.csv")
    above = quoted(r"--output-file above\.csv +# grows \(([-+\d.]+) 1/s\)")
    md = fmpy.read_model_description(str(fmu))
    v0 = next(v for v in md.modelVariables if v.name == "flow_velocity").start
    assert f"{float(v0):.1f}" == start
    for values, want in [({}, below), ({"flow_velocity": float(v_above)}, above)]:
        r = fmpy.simulate_fmu(str(fmu), start_values=values, output=["growth_rate"])
        got = r["growth_rate"][-1]
        fmt = "{:+.1f}" if want.startswith("+") else "{:.1f}"
        assert fmt.format(got) == want, f"{values}: growth rate {got} against the README's {want}"
