"""Point placement by effective independence (paper Sect. 3, eq 26) against an independent implementation:
pyserep's `select_dofs_eid` (PyPI) run on the candidate mode shapes `dwt place` exports, with every candidate
passed explicitly (no kinetic-energy pre-screen). The chosen set must be the same DOFs, and its Fisher
information det(Φ_jᵀΦ_j) must be at least that of 1000 random sets of the same size (on the paper plate; EfI is
greedy, see the test)."""
import json
import os
import subprocess

import numpy as np
import pytest

pyserep_selection = pytest.importorskip("pyserep.selection.dof_selector")

DWT = os.environ["DWT_BIN"]


def place(tmp_path, case, points, modes):
    out = subprocess.run(
        [DWT, "place", case, "--points", str(points), "--modes", str(modes), "--json", "--no-plots", "-o", str(tmp_path)],
        check=True, capture_output=True, text=True,
    )
    placement = json.loads(out.stdout)
    with open(tmp_path / "candidates.json") as f:
        cand = json.load(f)
    return placement, np.array(cand["node_ids"]), np.array(cand["phi_tz"])


@pytest.mark.parametrize("case", ["paper-plate", "experimental-plate"])
@pytest.mark.parametrize("points,modes", [(2, 2), (3, 3), (4, 4), (5, 5), (5, 4), (6, 3)])
def test_efi_matches_pyserep_and_beats_random_sets(tmp_path, case, points, modes):
    placement, node_ids, phi = place(tmp_path, case, points, modes)
    ours = sorted(p["node_id"] for p in placement["points"])
    master, kappa = pyserep_selection.select_dofs_eid(
        phi, np.arange(modes), n_master=points, candidate_dofs=np.arange(len(node_ids)), verbose=False
    )
    theirs = sorted(node_ids[master].tolist())
    assert ours == theirs, f"dwt {ours} vs pyserep {theirs}"
    assert placement["cond_phi_j"] == pytest.approx(kappa, rel=1e-9)
    # the EfI values of the final set sum to the number of target modes (trace of a rank-m projector)
    assert sum(p["efi"] for p in placement["points"]) == pytest.approx(modes, rel=1e-10)

    sub = phi[:, :modes]
    chosen = [list(node_ids).index(n) for n in ours]
    _, logdet = np.linalg.slogdet(sub[chosen].T @ sub[chosen])
    assert placement["fisher_log_det"] == pytest.approx(logdet, abs=1e-9)
    rng = np.random.default_rng(12345)
    worse = 0
    for _ in range(1000):
        rows = rng.choice(len(node_ids), size=points, replace=False)
        sign, ld = np.linalg.slogdet(sub[rows].T @ sub[rows])
        if sign <= 0 or ld <= logdet + 1e-12:
            worse += 1
    # EfI deletes greedily and so does not always reach the largest determinant: on the paper plate it
    # beats all 1000 random sets; on the coarse 48-candidate experimental plate one random 3-point set
    # of 1000 carries 2.4 % more (ln det -0.843 against -0.867), so there it must beat 99 % of them.
    need = 1000 if case == "paper-plate" else 990
    assert worse >= need, f"{1000 - worse} of 1000 random sets carry more Fisher information"


def test_points_by_hand_are_checked(tmp_path):
    def run(*extra):
        return subprocess.run([DWT, "place", "paper-plate", "--no-plots", "-o", str(tmp_path), *extra],
                              capture_output=True, text=True)

    r = run("--nodes", "91,91,100")
    assert r.returncode != 0 and "node given twice" in r.stderr and "91" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    r = run("--nodes", "91,100,99999")
    assert r.returncode != 0 and "99999" in r.stderr and "no such node" in r.stderr
    r = run("--nodes", "91,100,4")
    assert r.returncode != 0 and "points[3] = 4" in r.stderr and "constrained" in r.stderr
    r = run("--points", "500")
    assert r.returncode != 0 and "candidate" in r.stderr
    r = run("--points", "3", "--modes", "4")
    assert r.returncode != 0 and "4 target modes need at least 4 points" in r.stderr
