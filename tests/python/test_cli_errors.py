"""The `dwt` command line (DWT_BIN), against the independent numpy reference.

* `dwt rig CASE --json` prints exactly one JSON object whose size, exciter nodes, coupled poles and
  DC force gains equal the reference's, and writes a force FRF table equal to the reference FRF.
* `dwt sweep --json` runs the Fig. 16 sweep; its own check is within 1 %/1°, and its simulated FRF
  table (force_frf_sweep.csv) matches our exact ZOH-sampled reference within 1 %/1° at 5, 10, 20,
  50 and 100 Hz for every force.
* A malformed case file (unknown key, negative resistance_ohm, a node the modal model lacks, a
  TOML syntax error, a bad default, a bad --set) gives a non-zero exit, nothing on stdout and ONE
  line on stderr naming the file and line, the key and the value.

Tests skip, with the reason, when the binary or the subcommand does not exist yet.
"""

import json
import math
import subprocess

import numpy as np
import pytest

import dwt_reference as ref

CASE_TEXT = ref.case_path("paper-plate").read_text()


def _help() -> str:
    exe = ref.dwt_bin()
    if not exe.is_file():
        pytest.skip(f"DWT_BIN={exe} does not exist (build with cargo build --release)")
    p = subprocess.run([str(exe), "--help"], capture_output=True, text=True, timeout=30)
    return p.stdout + p.stderr


def need(sub: str):
    text = _help()
    listed = any(line.strip().startswith(sub + " ") or line.strip() == sub for line in text.splitlines())
    if not listed:
        pytest.skip(f"`{ref.dwt_bin()} --help` lists no `{sub}` subcommand yet")


def dwt(*args, cwd=None, timeout=120):
    return subprocess.run([str(ref.dwt_bin()), *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=timeout)


def one_json(stdout: str) -> dict:
    lines = [line for line in stdout.splitlines() if line.strip()]
    assert len(lines) == 1, f"expected one JSON line on stdout, got {len(lines)}"
    obj = json.loads(lines[0])
    assert isinstance(obj, dict)
    return obj


def read_table(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def complex_col(header, data, abs_name, phase_name):
    return data[:, header.index(abs_name)] * np.exp(1j * np.radians(data[:, header.index(phase_name)]))


# ---- dwt rig -------------------------------------------------------------------------------------


@pytest.mark.parametrize("case", ["paper-plate", "experimental-plate"])
def test_rig_json_matches_reference(case, reference, tmp_path):
    need("rig")
    r = reference(case)
    p = dwt("rig", ref.case_path(case), "--json", "-o", tmp_path / "out", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    s = one_json(p.stdout)
    j, n = r.n_exciters, r.n_modes
    assert (s["case"], s["n_modes"], s["n_exciters"], s["n_states"]) == (case, n, j, 2 * n + j)
    assert s["internal_step_s"] == r.internal_step_s
    assert [e["node"] for e in s["exciters"]] == [e.node for e in r.exciters]
    for e, er in zip(s["exciters"], r.exciters):
        assert e["params"] == er.params
    np.testing.assert_allclose(s["structure_frequencies_hz"], r.frequency_hz, rtol=1e-12)

    # Poles: one per complex pair (upper half-plane) plus the real ones, as (f = |λ|/2π, ζ).
    lam = r.poles()
    lam = lam[lam.imag >= 0]
    want = sorted((abs(z) / (2 * np.pi), -z.real / abs(z)) for z in lam)
    got = sorted((q["frequency_hz"], q["damping_ratio"]) for q in s["coupled_poles"])
    assert len(got) == len(want)
    np.testing.assert_allclose(np.array(got), np.array(want), rtol=1e-6, atol=1e-9)

    np.testing.assert_allclose(np.array(s["dc_force_gain_n_per_v"]), r.dc_gain()["exciter_force"], rtol=1e-8, atol=1e-9)

    # The model FRF table (forces per volt on amplifier 1) is the reference's continuous FRF.
    header, data = read_table(tmp_path / "out" / "force_frf_model.csv")
    f = data[:, 0]
    assert f.min() <= 5 and f.max() >= 100
    for i in range(j):
        got = complex_col(header, data, f"force{i + 1}_per_v1_abs_n_per_v", f"force{i + 1}_per_v1_phase_deg")
        want = np.array([r.frf(fk)["exciter_force"][i, 0] for fk in f])
        scale = np.max(np.abs(r.frf(100.0)["exciter_force"][:, 0]))
        assert np.max(np.abs(got - want) / np.maximum(np.abs(want), 1e-3 * scale)) < 1e-6, i + 1


# ---- dwt sweep ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "case, drive, extra",
    [("paper-plate", 1, []), ("experimental-plate", 2, ["--set", "demo.drive_exciter=2"])],
    ids=["paper-plate", "experimental-plate-drive2"],
)
def test_sweep_matches_reference(case, drive, extra, reference, tmp_path):
    need("sweep")
    r = reference(case)
    out = tmp_path / "out"
    p = dwt("sweep", case, *extra, "--json", "-o", out, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    d = one_json(p.stdout)
    assert d["case"] == case
    sweep = d["sweep"]
    assert sweep["drive"] == drive - 1  # 0-based in the JSON
    h = sweep["communication_step_s"]
    check = d["fig16_self_consistency"]
    assert max(check["max_amplitude_error_percent"]) < 1.0
    assert max(check["max_phase_error_deg"]) < 1.0
    for name in d["files"]:
        assert (out / name).is_file(), name

    header, data = read_table(out / "force_frf_sweep.csv")
    worst_amp = worst_ph = 0.0
    for f in (5.0, 10.0, 20.0, 50.0, 100.0):
        row = data[np.argmin(np.abs(data[:, 0] - f))]
        assert row[0] == f
        want = r.sampled_frf(f, h)["exciter_force"][:, drive - 1]
        for i in range(r.n_exciters):
            got = row[header.index(f"force{i + 1}_sweep_abs_n_per_v")] * np.exp(
                1j * math.radians(row[header.index(f"force{i + 1}_sweep_phase_deg")])
            )
            ratio = got / want[i]
            worst_amp = max(worst_amp, abs(abs(ratio) - 1) * 100)
            worst_ph = max(worst_ph, abs(math.degrees(np.angle(ratio))))
    assert worst_amp < 1.0 and worst_ph < 1.0, (worst_amp, worst_ph)
    # The table holds 10 significant digits, the agreement is as good as that.
    assert worst_amp < 1e-6 and worst_ph < 1e-6, (worst_amp, worst_ph)


# ---- malformed case files ------------------------------------------------------------------------


def _edit(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def _line_of(text: str, needle: str) -> int:
    for k, line in enumerate(text.splitlines(), start=1):
        if needle in line:
            return k
    raise AssertionError(needle)


MALFORMED = {
    # name: (edited case text, text on the offending line, fragments the message must contain)
    "unknown key": (
        _edit(CASE_TEXT, "internal_step_s = 1.0e-4", 'internal_step_s = 1.0e-4\ncolour = "red"'),
        'colour = "red"',
        ["colour"],
    ),
    "negative resistance_ohm": (
        _edit(CASE_TEXT, "node = 99   # tip, near the trailing edge", "node = 99\nresistance_ohm = -0.5"),
        "resistance_ohm = -0.5",
        ["exciters[2].resistance_ohm", "-0.5"],
    ),
    "non-existent node": (
        _edit(CASE_TEXT, "node = 62 ", "node = 12345 "),
        "node = 12345",
        ["node", "12345"],
    ),
    "TOML syntax error": (
        _edit(CASE_TEXT, "mass_kg = 0.66", "mass_kg = = 0.66"),
        "mass_kg = = 0.66",
        ["mass_kg"],
    ),
    "zero default inductance": (
        _edit(CASE_TEXT, "inductance_h = 5.86e-4", "inductance_h = 0.0"),
        "inductance_h = 0.0",
        ["exciter_defaults.inductance_h", "0"],
    ),
    "string where a number belongs": (
        _edit(CASE_TEXT, "internal_step_s = 1.0e-4", 'internal_step_s = "fast"'),
        'internal_step_s = "fast"',
        ["internal_step_s"],
    ),
}


@pytest.mark.parametrize("sub", ["rig", "check"])
@pytest.mark.parametrize("what", list(MALFORMED))
def test_malformed_case_is_one_line_error(what, sub, tmp_path):
    need(sub)
    text, offending, fragments = MALFORMED[what]
    path = tmp_path / "bad-case.toml"
    path.write_text(text)
    line = _line_of(text, offending)
    p = dwt(sub, path, "--json", "-o", tmp_path / "out", cwd=tmp_path)
    assert p.returncode != 0
    assert p.stdout.strip() == "", "nothing on stdout when the case is bad"
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    msg = lines[0]
    assert f"bad-case.toml:{line}" in msg, f"line {line} not named: {msg}"
    for frag in fragments:
        assert frag in msg, f"{frag!r} not in {msg!r}"


def test_bad_set_override_is_one_line_error(tmp_path):
    need("rig")
    p = dwt("rig", ref.case_path("paper-plate"), "--set", "exciters.2.resistance_ohm=-1", "--json", "-o", tmp_path, cwd=tmp_path)
    assert p.returncode != 0 and p.stdout.strip() == ""
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert "resistance_ohm" in lines[0] and "-1" in lines[0]


def test_missing_case_file_is_one_line_error(tmp_path):
    need("rig")
    p = dwt("rig", tmp_path / "nope.toml", "--json", cwd=tmp_path)
    assert p.returncode != 0 and p.stdout.strip() == ""
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "nope.toml" in lines[0], p.stderr
