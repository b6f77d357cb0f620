"""Every CSV the `dwt` commands write, read with Python's csv module as any tool would: one header of
plain snake_case names (no `_pct`: percentages end in `_percent`), integers that parse as int (mode and
node numbers, point counts, failures), categories by name (placement "efi"/"spillover", method "pk",
...) and never as numbers, every other cell a finite float, and an empty cell only where a value may not
exist (no flutter in range). Each command runs on small settings (one seed, one Mach number, ...).
"""

import csv
import math
import re
import subprocess

import pytest

import dwt_reference as ref

# counts per Monte Carlo cell and of the placement search
INT_PATTERN = re.compile(r"^((draws|other_branch_first|divergence_first)_at_\d+_percent|search_(sets_scored|rejected_other_branch))$")
INT_COLUMNS = {"mode", "node_id", "points", "failures", "drive_channel", "rank", "flutter_branch_mode", "seed", "sign"}
# category -> its allowed names (None: any word that is not a number)
CATEGORIES = {
    "placement": {"efi", "spillover"},
    "method": {"pk", "k", "state_space"},
    "model": {"shape", "sensor", "both"},
    "converged": {"true", "false"},
    "k_in_list": {"true", "false"},
    "remedy": None,
    "kind": None,
    "parameter": None,
    "first_onset": None,
}
# columns whose value may not exist: no damping (aero-free branch), no flutter or no instability in range,
# no standard error of a cell with one draw, a draw whose branch (or divergence) does not go unstable
NULLABLE = re.compile(
    r"^(damping_g|flutter_speed_m_s|flutter_frequency_hz|reduced_frequency|density_kg_m3|flutter_branch_mode"
    r"|speed_m_s|frequency_hz|error_percent|(efi|spillover)_(speed_m_s|error_percent)"
    r"|se_error_percent_at_\d+_percent|(branch|first|divergence)_(speed_m_s|error_percent)"
    # the placement search's counts: only spillover-aware rows had a search
    r"|search_(sets_scored|rejected_other_branch))$"
)
HEADER_NAME = re.compile(r"^[a-z][a-z0-9_.]*$")

SMALL = ["--seeds", "1"]
COMMANDS = {
    "rig": (["rig", "paper-plate"], ["force_frf_model.csv", "rig_poles.csv"]),
    "modes": (["modes", "experimental-plate", "--no-plots"], ["frequencies.csv", "shapes.csv"]),
    "flutter": (
        ["flutter", "paper-plate", "--no-plots"],
        ["vg_pk_M0.8.csv", "vg_k_M0.8.csv", "vg_state_space_M0.8.csv", "flutter_summary.csv"],
    ),
    "controller": (["controller", "experimental-plate"], ["loop_sigma.csv"]),
    "tracking": (["study", "tracking", "experimental-plate"], ["tracking.csv"]),
    "sensitivity": (["study", "sensitivity", "experimental-plate"], ["sensitivity.csv"]),
    "table2": (["study", "table2", "experimental-plate", "--points", "2", "--noise-percent", "0,5", *SMALL], ["table2.csv"]),
    "delay": (
        ["study", "delay", "paper-plate", "--delay-ms", "0,1", "--noise-percent", "0", "--n-points", "2", *SMALL],
        ["delay.csv", "delay_remedies.csv"],
    ),
    "mach": (["study", "mach", "experimental-plate", "--mach", "0.6", "--n-points", "2"], ["mach.csv"]),
    "noise": (["study", "noise", "experimental-plate", "--noise-percent", "5", "--n-points", "2", *SMALL], ["noise.csv"]),
    "loop-time": (["loop", "experimental-plate", "--method", "time"], ["loop_decays.csv"]),
}


def is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def check_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    assert len(rows) >= 2, f"{path.name}: a header and at least one row"
    header, body = rows[0], rows[1:]
    assert len(set(header)) == len(header), f"{path.name}: repeated column names {header}"
    for name in header:
        assert HEADER_NAME.match(name), f"{path.name}: column name {name!r} is not a plain snake_case name"
        assert "_pct" not in name + "_", f"{path.name}: {name!r}: percentages end in _percent"
    for i, row in enumerate(body, start=2):
        assert len(row) == len(header), f"{path.name}:{i}: {len(row)} cells for {len(header)} columns"
        for name, cell in zip(header, row):
            where = f"{path.name}:{i} {name}={cell!r}"
            if cell == "":
                assert NULLABLE.match(name), f"{where}: empty, but this value always exists"
            elif name in INT_COLUMNS or INT_PATTERN.match(name):
                assert re.fullmatch(r"-?\d+", cell), f"{where}: not an integer"
                int(cell)
            elif name in CATEGORIES:
                allowed = CATEGORIES[name]
                assert not is_number(cell), f"{where}: a category written as a number"
                assert allowed is None or cell in allowed, f"{where}: not one of {sorted(allowed)}"
            else:
                assert math.isfinite(float(cell)), f"{where}: not a finite number"
    return header, body


@pytest.mark.parametrize("name", list(COMMANDS))
def test_every_csv_reads_with_typed_columns(name, tmp_path):
    args, expected = COMMANDS[name]
    out = tmp_path / "out"
    p = subprocess.run(
        [str(ref.dwt_bin()), *args, "--quiet", "-o", str(out)], capture_output=True, text=True, timeout=300
    )
    assert p.returncode == 0, p.stderr
    written = sorted(out.rglob("*.csv"))
    assert {f.name for f in written} >= set(expected), [f.name for f in written]
    tables = {f.name: check_csv(f) for f in written}
    if name == "table2":
        # one row per (points, placement): the count an int, the placement by name, the level in the name
        header, body = tables["table2.csv"]
        keys = [(int(r[header.index("points")]), r[header.index("placement")]) for r in body]
        assert keys == [(2, "efi"), (2, "spillover")]
        assert "speed_m_s_at_5_percent" in header and "mean_error_percent_at_0_percent" in header
