//! Matrix Market export of the constrained K and M, with the DOF map, so the same eigenproblem
//! can be solved in scipy (`scipy.io.mmread`), MATLAB (`mmread.m`) or brought to NASTRAN as
//! DMIG entries (the map gives GRID id and component 1-6 per row).
//!
//! `K.mtx`, `M.mtx`: `%%MatrixMarket matrix coordinate real symmetric`, lower triangle, 1-based.
//! `dofs.csv`: `equation,node_id,component,nastran_component` (equation 1-based = mtx row).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::assemble::Assembled;
use super::error::FeError;
use super::mesh::{component_dof, FeModel};
use super::sparse::CscMatrix;

/// Matrix Market text of the lower triangle of a symmetric CSC matrix.
pub fn to_matrix_market(a: &CscMatrix, comment: &str) -> String {
    let mut entries = 0;
    for j in 0..a.n {
        for p in a.col_ptr[j]..a.col_ptr[j + 1] {
            if a.row_idx[p] >= j {
                entries += 1;
            }
        }
    }
    let mut s = String::with_capacity(entries * 40);
    s.push_str("%%MatrixMarket matrix coordinate real symmetric\n");
    for line in comment.lines() {
        let _ = writeln!(s, "% {line}");
    }
    let _ = writeln!(s, "{} {} {}", a.n, a.n, entries);
    for j in 0..a.n {
        for p in a.col_ptr[j]..a.col_ptr[j + 1] {
            let i = a.row_idx[p];
            if i >= j {
                let _ = writeln!(s, "{} {} {:.17e}", i + 1, j + 1, a.values[p]);
            }
        }
    }
    s
}

/// Parse a symmetric coordinate Matrix Market file (both triangles filled in).
pub fn from_matrix_market(text: &str) -> Result<CscMatrix, FeError> {
    let bad = |m: &str| FeError::Numerical {
        what: "Matrix Market".into(),
        message: m.to_string(),
    };
    let mut lines = text.lines().filter(|l| !l.starts_with('%') && !l.trim().is_empty());
    let header = lines.next().ok_or_else(|| bad("empty file"))?;
    let dims: Vec<usize> = header.split_whitespace().filter_map(|t| t.parse().ok()).collect();
    if dims.len() != 3 || dims[0] != dims[1] {
        return Err(bad("expected a square coordinate matrix"));
    }
    let mut t = Vec::with_capacity(2 * dims[2]);
    for l in lines {
        let f: Vec<&str> = l.split_whitespace().collect();
        if f.len() != 3 {
            return Err(bad(&format!("bad entry line: {l}")));
        }
        let i: usize = f[0].parse().map_err(|_| bad(l))?;
        let j: usize = f[1].parse().map_err(|_| bad(l))?;
        let v: f64 = f[2].parse().map_err(|_| bad(l))?;
        if i == 0 || j == 0 || i > dims[0] || j > dims[0] {
            return Err(bad(&format!("index out of range: {l}")));
        }
        t.push((i - 1, j - 1, v));
        if i != j {
            t.push((j - 1, i - 1, v));
        }
    }
    Ok(CscMatrix::from_triplets(dims[0], t))
}

/// Write K.mtx, M.mtx and dofs.csv into `dir`; returns the paths.
pub fn export(dir: &Path, model: &FeModel, asm: &Assembled) -> Result<Vec<PathBuf>, FeError> {
    std::fs::create_dir_all(dir).map_err(|source| FeError::Io {
        path: dir.display().to_string(),
        source,
    })?;
    let note = format!(
        "dwt-flutter FE model '{}': {} free DOFs ({} constrained, {} empty removed); SI units; rows in dofs.csv",
        model.name,
        asm.dof_map.n_free(),
        asm.dof_map.n_constrained(),
        asm.dof_map.n_empty()
    );
    let mut dofs = String::from("equation,node_id,component,nastran_component\n");
    for (e, &(p, c)) in asm.dof_map.dofs.iter().enumerate() {
        let _ = writeln!(
            dofs,
            "{},{},{},{}",
            e + 1,
            model.nodes[p].id,
            c.name(),
            component_dof(c) + 1
        );
    }
    let files = [
        ("K.mtx", to_matrix_market(&asm.k, &format!("stiffness K\n{note}"))),
        ("M.mtx", to_matrix_market(&asm.m, &format!("mass M\n{note}"))),
        ("dofs.csv", dofs),
    ];
    let mut out = Vec::new();
    for (name, text) in files {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|source| FeError::Io {
            path: path.display().to_string(),
            source,
        })?;
        out.push(path);
    }
    Ok(out)
}
