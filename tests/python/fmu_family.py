"""Where the FMU family of a case is (written by `dwt fmu CASE -o DIR`; scripts/test.sh puts it under
DWT_FMU_DIR/family/<case>/) and what `dwt fmu` says about it in family.json."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import dwt_reference as ref

FAMILY_CASES = ["paper-plate", "experimental-plate"]


def family_dir(case: str = "paper-plate") -> Path:
    d = ref.fmu_dir() / "family" / case
    if not (d / "family.json").is_file():
        pytest.fail(f"{d}/family.json missing: build the family with `dwt fmu {case} -o {d}` (scripts/test.sh does)")
    return d


def family_info(case: str = "paper-plate") -> dict:
    """family.json: the loop's points, step, and the speeds `dwt fmu` computed for the family."""
    return json.loads((family_dir(case) / "family.json").read_text())


def family_fmu(name: str, case: str = "paper-plate") -> Path:
    """DwtRig, DwtLoop, DwtAero or DwtController of the family."""
    return family_dir(case) / f"{name}.fmu"
