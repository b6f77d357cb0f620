//! Kammer's effective independence (paper eq 26): delete the least independent candidate until j remain.

use super::error::{invalid, PlacementError};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// What EfI kept, and how it got there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EfiSelection {
    /// Rows of Φ kept, in their original order.
    pub kept: Vec<usize>,
    /// Final EfI value E_ii of each kept row (same order); they sum to the number of target modes.
    pub efi: Vec<f64>,
    /// Rows deleted, first deleted first.
    pub deleted: Vec<usize>,
    /// ln det(Φ_jᵀΦ_j) of the kept rows: the Fisher information (eq 25, σ = 1) EfI maximises greedily.
    pub fisher_log_det: f64,
}

/// EfI diagonal E_ii = φ_iᵀ(ΦᵀΦ)⁻¹φ_i of the rows `rows` of `phi`; None when ΦᵀΦ is singular.
pub fn efi_values(phi: &DMatrix<f64>, rows: &[usize]) -> Option<(Vec<f64>, f64)> {
    let sub = phi.select_rows(rows);
    let fisher = sub.transpose() * &sub; // eq 25 with σ = 1
    let chol = fisher.clone().cholesky()?;
    let log_det = 2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
    // E_ii = ‖L⁻¹ φ_i‖²
    let x = chol.l().solve_lower_triangular(&sub.transpose())?;
    let e = (0..rows.len()).map(|i| x.column(i).norm_squared()).collect();
    Some((e, log_det))
}

/// Keep `j` of the rows of `phi` (candidates × target modes) by effective independence. Ties go to the
/// lower row index being deleted, as a plain argmin does.
pub fn effective_independence(phi: &DMatrix<f64>, j: usize) -> Result<EfiSelection, PlacementError> {
    let (n, m) = phi.shape();
    if m == 0 {
        return Err(invalid(
            "modes",
            0,
            "effective independence needs at least one target mode",
        ));
    }
    if j < m {
        return Err(invalid(
            "points",
            j,
            format!("{m} target modes need at least {m} points (Φ_jᵀΦ_j is singular with fewer)"),
        ));
    }
    if j > n {
        return Err(invalid("points", j, format!("only {n} candidate DOFs")));
    }
    if let Some((r, c)) = (0..n)
        .flat_map(|r| (0..m).map(move |c| (r, c)))
        .find(|&(r, c)| !phi[(r, c)].is_finite())
    {
        return Err(invalid(
            format!("mode shape [{}][{}]", r + 1, c + 1),
            phi[(r, c)],
            "must be finite",
        ));
    }
    let mut rows: Vec<usize> = (0..n).collect();
    let mut deleted = Vec::with_capacity(n - j);
    let singular = || {
        invalid(
            "modes",
            m,
            "the candidate DOFs cannot tell these modes apart (Φᵀ Φ is singular): use fewer modes or more candidates",
        )
    };
    while rows.len() > j {
        let (e, _) = efi_values(phi, &rows).ok_or_else(singular)?;
        let (worst, _) = e.iter().enumerate().fold(
            (0, f64::INFINITY),
            |best, (i, &v)| if v < best.1 { (i, v) } else { best },
        );
        deleted.push(rows.remove(worst));
    }
    let (efi, fisher_log_det) = efi_values(phi, &rows).ok_or_else(singular)?;
    Ok(EfiSelection {
        kept: rows,
        efi,
        deleted,
        fisher_log_det,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn efi_values_sum_to_the_number_of_modes_and_equal_one_at_j_equal_m() {
        let phi = DMatrix::from_fn(30, 3, |r, c| ((r as f64 + 1.0) * (c as f64 + 1.0) * 0.37).sin());
        let s = effective_independence(&phi, 7).unwrap();
        assert_eq!(s.kept.len(), 7);
        assert!((s.efi.iter().sum::<f64>() - 3.0).abs() < 1e-12);
        let s3 = effective_independence(&phi, 3).unwrap();
        for v in &s3.efi {
            assert!((v - 1.0).abs() < 1e-12, "{v}");
        }
    }

    #[test]
    fn each_deletion_removes_the_smallest_diagonal_of_the_projector() {
        // the projector E = Φ(ΦᵀΦ)⁻¹Φᵀ formed explicitly with a matrix inverse (eq 26), step by step
        let phi = DMatrix::from_fn(12, 3, |r, c| {
            ((r as f64 + 0.5) * (c as f64 + 1.3)).cos() + 0.1 * r as f64
        });
        let s = effective_independence(&phi, 4).unwrap();
        let mut rows: Vec<usize> = (0..12).collect();
        for &d in &s.deleted {
            let sub = phi.select_rows(&rows);
            let e = &sub * (sub.transpose() * &sub).try_inverse().unwrap() * sub.transpose();
            let argmin = (0..rows.len())
                .min_by(|&a, &b| e[(a, a)].total_cmp(&e[(b, b)]))
                .unwrap();
            assert_eq!(rows[argmin], d);
            rows.remove(argmin);
        }
        assert_eq!(rows, s.kept);
        // with 4 points for 3 modes the values are in (0, 1] and sum to 3
        assert!(s.efi.iter().all(|&v| v > 0.0 && v <= 1.0 + 1e-12));
    }

    #[test]
    fn fewer_points_than_modes_is_an_error() {
        let phi = DMatrix::from_fn(10, 4, |r, c| (r * c) as f64 + 1.0);
        let e = effective_independence(&phi, 3).unwrap_err().to_string();
        assert!(e.contains("points = 3") && e.contains("4 target modes"), "{e}");
        let e = effective_independence(&phi, 11).unwrap_err().to_string();
        assert!(e.contains("only 10 candidate"), "{e}");
    }
}
