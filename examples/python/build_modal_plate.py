"""Build ModalPlate.fmu (pythonfmu) for the structure in a modal_points.json.

    /work/venv/bin/python examples/python/build_modal_plate.py FAMILY_DIR/modal_points.json -d OUTDIR

The same as `pythonfmu build -f examples/python/modal_plate/ModalPlate.py modal_points.json -d OUTDIR`
run from the json's directory (the project file lands in resources/ under its own name, and the FMU
reads resources/modal_points.json). This script copies the json under that name first, so any file
name works, and returns the FMU's path when imported (build()).
"""

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

from pythonfmu import FmuBuilder

SCRIPT = Path(__file__).resolve().parent / "modal_plate" / "ModalPlate.py"


def build(modal_points: str | Path, outdir: str | Path) -> Path:
    with tempfile.TemporaryDirectory(prefix="modal-plate-") as tmp:
        project = Path(tmp) / "modal_points.json"
        shutil.copyfile(modal_points, project)
        return Path(FmuBuilder.build_FMU(SCRIPT, dest=outdir, project_files=[project]))


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("modal_points", help="modal_points.json (dwt-modal-points/1)")
    p.add_argument("-d", "--dest", default=".", help="output directory (default .)")
    a = p.parse_args(argv)
    print(build(a.modal_points, a.dest))


if __name__ == "__main__":
    main(sys.argv[1:])
