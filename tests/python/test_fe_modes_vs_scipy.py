"""`dwt modes --export-matrices` writes K and M that scipy solves to the same frequencies."""
import json
import os
import subprocess

import numpy as np
import scipy.io
import scipy.linalg
import scipy.sparse.linalg

DWT = os.environ.get("DWT_BIN", os.path.join(os.path.dirname(__file__), "..", "..", "target", "release", "dwt"))


def run_modes(case, tmp_path, *extra):
    out = subprocess.run(
        [DWT, "modes", case, "--json", "--no-plots", "-o", str(tmp_path / "out"),
         "--export-matrices", str(tmp_path / "mtx"), *extra],
        check=True, capture_output=True, text=True,
    )
    return json.loads(out.stdout)


def test_paper_plate_frequencies_match_scipy_dense_and_eigsh(tmp_path):
    report = run_modes("paper-plate", tmp_path)
    K = scipy.io.mmread(str(tmp_path / "mtx" / "K.mtx")).toarray()
    M = scipy.io.mmread(str(tmp_path / "mtx" / "M.mtx")).toarray()
    n = len(report["frequencies_hz"])
    assert K.shape[0] == report["n_free_dofs"]
    w2 = scipy.linalg.eigh(K, M, eigvals_only=True, subset_by_index=[0, n - 1])
    f_dense = np.sqrt(w2) / (2 * np.pi)
    f_ours = np.array(report["frequencies_hz"])
    assert np.max(np.abs(f_ours - f_dense) / f_dense) < 1e-8
    w2s, _ = scipy.sparse.linalg.eigsh(scipy.io.mmread(str(tmp_path / "mtx" / "K.mtx")).tocsc(), k=n,
                                       M=scipy.io.mmread(str(tmp_path / "mtx" / "M.mtx")).tocsc(),
                                       sigma=0, which="LM")
    assert np.max(np.abs(f_ours - np.sqrt(np.sort(w2s)) / (2 * np.pi)) / f_ours) < 1e-8
    # First bending and first torsion sit in the 5-20 Hz band of the controller weights.
    assert 5.0 < f_ours[0] < 20.0 and 5.0 < f_ours[1] < 20.0


def test_dof_map_names_every_row(tmp_path):
    report = run_modes("experimental-plate", tmp_path)
    lines = (tmp_path / "mtx" / "dofs.csv").read_text().strip().splitlines()
    assert lines[0] == "equation,node_id,component,nastran_component"
    assert len(lines) - 1 == report["n_free_dofs"]
    # The clamped edge (nodes 1..6) is not in the system.
    assert all(int(l.split(",")[1]) > 6 for l in lines[1:])
