"""Shared fixtures of the Python suite: where the built artefacts are, extracted FMUs, reference
models, and a summary of measured numbers printed at the end of the run (also under -q).

DWT_BIN and DWT_FMU_DIR (set by scripts/test.sh) default to release/dwt and fmu under
cargo's target directory ($CARGO_TARGET_DIR, else target/ in the repository).
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import dwt_reference as ref  # noqa: E402

os.environ.setdefault("DWT_BIN", str(ref.dwt_bin()))
os.environ.setdefault("DWT_FMU_DIR", str(ref.fmu_dir()))

# Lines tests want shown after the run (measured errors), whatever the verbosity.
REPORT: list[str] = []


def report(line: str) -> None:
    REPORT.append(line)


def pytest_sessionfinish(session):
    # under pytest-xdist each worker hands its lines to the controller, which prints them
    out = getattr(session.config, "workeroutput", None)
    if out is not None:
        out["dwt_report"] = list(REPORT)


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    REPORT.extend(getattr(node, "workeroutput", {}).get("dwt_report", []))


def pytest_terminal_summary(terminalreporter):
    if REPORT:
        terminalreporter.section("dwt measured values")
        for line in REPORT:
            terminalreporter.write_line(line)


@pytest.fixture(scope="session")
def fmu_dir() -> Path:
    d = ref.fmu_dir()
    if not d.is_dir():
        pytest.fail(f"DWT_FMU_DIR={d} does not exist: build the FMUs first (scripts/test.sh does)")
    return d


@pytest.fixture(scope="session")
def all_fmus(fmu_dir) -> list[Path]:
    fmus = sorted(fmu_dir.rglob("*.fmu"))
    if not fmus:
        pytest.fail(f"no .fmu under {fmu_dir}")
    return fmus


@pytest.fixture(scope="session")
def scratch():
    d = Path(tempfile.mkdtemp(prefix="dwt-pytest-"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def extracted(scratch):
    """extracted(case) -> (unzip_dir, model_description) of the case's FMU, extracted once."""
    import fmpy

    cache: dict[str, tuple[str, object]] = {}

    def get(case: str):
        if case not in cache:
            path = ref.case_fmu(case)
            if not path.is_file():
                pytest.fail(
                    f"{path} is missing: build it with `cargo fmu {case} -o {path.parent} --no-build` "
                    "(scripts/test.sh builds every shipped case)"
                )
            md = fmpy.read_model_description(str(path))
            unzip = fmpy.extract(str(path), unzipdir=str(scratch / f"unzip-{case}"))
            cache[case] = (unzip, md)
        return cache[case]

    return get


@pytest.fixture(scope="session")
def reference():
    """reference(case) -> RigReference built from the case TOML and its modal JSON."""
    cache: dict[str, ref.RigReference] = {}

    def get(case: str) -> ref.RigReference:
        if case not in cache:
            cache[case] = ref.RigReference.from_case(ref.case_path(case))
        return cache[case]

    return get


@pytest.fixture
def rig(extracted):
    """rig(case, name=..., log=...) -> instantiated RigInstance; freed after the test."""
    made: list[ref.RigInstance] = []

    def make(case: str = "paper-plate", name: str = "rig", log: ref.LogCapture | None = None, guid=None):
        unzip, md = extracted(case)
        inst = ref.RigInstance(unzip, md, name=name, log=log, guid=guid).instantiate()
        made.append(inst)
        return inst

    yield make
    for inst in reversed(made):
        inst.free()
