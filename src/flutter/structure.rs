//! The structure a flutter solution sees: generalised mass, damping and stiffness over the modes
//! the aerodynamic model uses, and their in-vacuo modes (the branches a sweep starts from).

use super::error::{invalid, numerical, FlutterError};
use crate::structure::modal_model::ModalModel;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// M q̈ + C q̇ + K q = q∞ Q q (SI, generalised coordinates). Plain rows so it serialises.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StructuralMatrices {
    pub mass: Vec<Vec<f64>>,
    pub damping: Vec<Vec<f64>>,
    pub stiffness: Vec<Vec<f64>>,
}

/// Real n × n matrices of a `StructuralMatrices`, and its in-vacuo modes.
#[derive(Debug, Clone)]
pub struct Structure {
    pub m: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub k: DMatrix<f64>,
    /// Undamped natural frequencies (rad/s), increasing.
    pub vacuum_omega: Vec<f64>,
    /// Mass-normalised in-vacuo mode shapes (columns), same order.
    pub vacuum_shapes: DMatrix<f64>,
}

impl StructuralMatrices {
    /// Diagonal matrices of the first `n` modes: m_j, 2 ζ_j ω_j m_j, ω_j² m_j.
    pub fn from_modal(modal: &ModalModel, n: usize) -> StructuralMatrices {
        let g = modal.generalised_matrices(n);
        let rows = |a: &DMatrix<f64>| -> Vec<Vec<f64>> { a.row_iter().map(|r| r.iter().copied().collect()).collect() };
        StructuralMatrices {
            mass: rows(&g.mass),
            damping: rows(&g.damping),
            stiffness: rows(&g.stiffness),
        }
    }

    pub fn n(&self) -> usize {
        self.mass.len()
    }

    /// Check sizes and values, factor M, find the in-vacuo modes.
    pub fn build(&self) -> Result<Structure, FlutterError> {
        let n = self.n();
        if n == 0 {
            return Err(invalid("structure.mass", "[]", "needs at least one mode"));
        }
        let mut mats = Vec::new();
        for (name, rows) in [
            ("mass", &self.mass),
            ("damping", &self.damping),
            ("stiffness", &self.stiffness),
        ] {
            if rows.len() != n || rows.iter().any(|r| r.len() != n) {
                return Err(invalid(
                    format!("structure.{name}"),
                    "matrix",
                    format!("must be {n} x {n}"),
                ));
            }
            if let Some(v) = rows.iter().flatten().find(|v| !v.is_finite()) {
                return Err(invalid(format!("structure.{name}"), v, "every entry must be finite"));
            }
            mats.push(DMatrix::from_fn(n, n, |i, j| rows[i][j]));
        }
        let (m, c, k) = (mats[0].clone(), mats[1].clone(), mats[2].clone());
        let chol = m.clone().cholesky().ok_or_else(|| {
            invalid(
                "structure.mass",
                "matrix",
                "must be symmetric positive definite (a modal mass <= 0?)",
            )
        })?;
        // K φ = ω² M φ through L⁻¹ K L⁻ᵀ (symmetric)
        let l = chol.l();
        let linv = l
            .clone()
            .try_inverse()
            .ok_or_else(|| numerical("in-vacuo modes", "the mass matrix's Cholesky factor is singular"))?;
        let a = &linv * &k * linv.transpose();
        let a = (&a + a.transpose()) * 0.5;
        let eig = crate::linalg::symmetric_eigen(a, "in-vacuo modes (L⁻¹ K L⁻ᵀ)")?;
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        let mut vacuum_omega = Vec::with_capacity(n);
        let mut vacuum_shapes = DMatrix::zeros(n, n);
        for (col, &i) in order.iter().enumerate() {
            let lam = eig.eigenvalues[i];
            if lam < -1e-9 * eig.eigenvalues.amax().max(1e-300) {
                return Err(invalid(
                    "structure.stiffness",
                    format!("eigenvalue {lam:.4e}"),
                    "the structure is unstable on its own (negative stiffness)",
                ));
            }
            vacuum_omega.push(lam.max(0.0).sqrt());
            let phi = linv.transpose() * eig.eigenvectors.column(i);
            vacuum_shapes.set_column(col, &phi);
        }
        Ok(Structure {
            m,
            c,
            k,
            vacuum_omega,
            vacuum_shapes,
        })
    }
}

impl Structure {
    pub fn n(&self) -> usize {
        self.m.nrows()
    }

    /// Share of each in-vacuo mode in a (complex) generalised-coordinate vector: |φ_jᵀ M x|²,
    /// normalised to sum 1.
    pub fn participation(&self, x: &nalgebra::DVector<crate::aero::C64>) -> Vec<f64> {
        let mx = self.m.map(crate::aero::C64::from) * x;
        let c: Vec<f64> = (0..self.n())
            .map(|j| {
                let phi = self.vacuum_shapes.column(j).map(crate::aero::C64::from);
                phi.dot(&mx).norm_sqr()
            })
            .collect();
        let s: f64 = c.iter().sum();
        c.iter().map(|v| if s > 0.0 { v / s } else { 0.0 }).collect()
    }
}
