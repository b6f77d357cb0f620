//! Generalised-force equivalence (paper eqs 27-28, docs/physics.md).
//!
//! The loop measures the structure at j points, U = Φ_j q (Φ_j: j points × n truth modes), estimates the m
//! modal coordinates its aerodynamic model carries, q̂ = Φ̂_j⁺ U (eq 27, Φ̂_j: j × m, the shapes the loop
//! believes, possibly perturbed), computes the generalised aerodynamic forces f̄ = q∞ Q_mm q̂ and asks the
//! exciters for the point forces f_ref = (Φ̂_jᵀ)⁺ f̄ (eq 28). The structure feels Φ_jᵀ f_ref on all n modes.
//! With ideal actuation the loop is therefore the frequency-domain operator
//!   Q_dwt(ik) = P Q_mm(ik) T e^{−iωτ},  T = Φ̂_j⁺ Φ_j (m × n),  P = Φ_jᵀ (Φ̂_jᵀ)⁺ (n × m),
//! which any flutter solver can take. Eq 27 needs j ≥ m; eq 28 as printed, [Φ_jΦ_jᵀ]⁻¹Φ_j, needs j ≤ m; the
//! pseudo-inverse covers both, and they coincide at j = m.

pub mod noise;

use crate::aero::gaf::{ComplexMatrix, GafSet};
use crate::linalg::{pseudo_inverse, EigenError};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Relative singular-value cut of the pseudo-inverses; below it Φ̂_j counts as rank deficient.
const RCOND: f64 = 1e-10;

/// Condition number of Φ̂_j above which the estimate q̂ is noise, not modal coordinates.
pub const MAX_CONDITION: f64 = 1e6;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EquivalenceError {
    #[error("{field} = {value}: {reason}")]
    Invalid {
        field: String,
        value: String,
        reason: String,
    },
    #[error(transparent)]
    Numerical(#[from] EigenError),
}

fn invalid(field: &str, value: impl ToString, reason: impl Into<String>) -> EquivalenceError {
    EquivalenceError::Invalid {
        field: field.to_string(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// The loop's estimator and force mapping, and the modal operators they make.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Equivalence {
    /// Points j.
    pub n_points: usize,
    /// Modes of the aerodynamic model m (estimated and forced).
    pub n_aero_modes: usize,
    /// Modes of the truth structure n.
    pub n_truth_modes: usize,
    /// Estimator Φ̂_j⁺ (m × j): q̂ = E U (eq 27).
    pub estimator: DMatrix<f64>,
    /// Force mapping (Φ̂_jᵀ)⁺ (j × m): f_ref = F f̄ (eq 28).
    pub force_map: DMatrix<f64>,
    /// T = Φ̂_j⁺ Φ_j (m × n): truth modal coordinates to estimates.
    pub t: DMatrix<f64>,
    /// P = Φ_jᵀ (Φ̂_jᵀ)⁺ (n × m): generalised forces of the aero model to those on every truth mode.
    pub p: DMatrix<f64>,
    /// 2-norm condition number of Φ̂_j.
    pub cond_phi_hat: f64,
    /// The true shapes at the points Φ_j (j × n): what the structure feels the point forces through.
    pub phi_j: DMatrix<f64>,
    /// Which truth modes (0-based) the aero model carries: the first m unless the loop names them.
    #[serde(default)]
    pub aero_mode_indices: Vec<usize>,
}

impl Equivalence {
    /// `phi_j`: true shapes at the points (j × n); `phi_hat_j`: the loop's shapes (j × m, m ≤ n).
    #[allow(non_snake_case)]
    pub fn new(phi_j: &DMatrix<f64>, phi_hat_j: &DMatrix<f64>) -> Result<Self, EquivalenceError> {
        let (j, n) = phi_j.shape();
        let m = phi_hat_j.ncols();
        if phi_hat_j.nrows() != j {
            return Err(invalid(
                "loop shapes",
                format!("{} x {m}", phi_hat_j.nrows()),
                format!("need one row per point ({j})"),
            ));
        }
        if m == 0 || m > n {
            return Err(invalid(
                "loop.modes",
                m,
                format!("the aero model's modes must be in 1..={n} (the structure's modes)"),
            ));
        }
        if m > j {
            return Err(invalid(
                "loop.modes",
                m,
                format!("{j} points cannot resolve {m} modes (T = Φ̂_j⁺Φ_j would be rank deficient): use at most {j} modes or more points"),
            ));
        }
        let (estimator, cond) = pseudo_inverse(phi_hat_j, RCOND, "Φ̂_j (loop mode shapes at the points)")?;
        if cond.is_nan() || cond > MAX_CONDITION {
            return Err(invalid(
                "points",
                format!("cond(Φ̂_j) = {cond:.3e}"),
                format!("the points cannot tell the {m} modes apart (condition above {MAX_CONDITION:.0e}): the modal estimate would be meaningless; move or add points, or use fewer modes"),
            ));
        }
        let (force_map, _) = pseudo_inverse(&phi_hat_j.transpose(), RCOND, "Φ̂_jᵀ")?;
        let t = &estimator * phi_j;
        let p = phi_j.transpose() * &force_map;
        Ok(Equivalence {
            n_points: j,
            n_aero_modes: m,
            n_truth_modes: n,
            estimator,
            force_map,
            t,
            p,
            cond_phi_hat: cond,
            phi_j: phi_j.clone(),
            aero_mode_indices: (0..m).collect(),
        })
    }

    /// Q_mm: the rows and columns of a truth GAF matrix of the modes the aero model carries.
    pub fn q_mm<T: nalgebra::Scalar + Copy>(&self, q: &DMatrix<T>) -> DMatrix<T> {
        let idx = &self.aero_mode_indices;
        DMatrix::from_fn(idx.len(), idx.len(), |r, c| q[(idx[r], idx[c])])
    }

    /// Q_dwt(ik) = P Q_mm(ik) T at every (Mach, k) of a truth GAF set (n × n; its top-left m × m block is the
    /// loop's aerodynamic model), without delay. The result is an n × n GAF set any flutter solver takes.
    pub fn dwt_gaf_set(&self, truth: &GafSet) -> Result<GafSet, EquivalenceError> {
        let (n, m) = (self.n_truth_modes, self.n_aero_modes);
        if truth.n_modes != n {
            return Err(invalid(
                "gaf.n_modes",
                truth.n_modes,
                format!("the equivalence was built for {n} truth modes"),
            ));
        }
        let pc = self.p.map(crate::aero::C64::from);
        let tc = self.t.map(crate::aero::C64::from);
        let mut out = truth.clone();
        out.method = format!(
            "{} through the DWT ({} points, {m} aero modes)",
            truth.method, self.n_points
        );
        for (mi, row) in out.q.iter_mut().enumerate() {
            for (ki, q) in row.iter_mut().enumerate() {
                let qmm = self.q_mm(&truth.q_matrix(mi, ki));
                *q = ComplexMatrix::from_matrix(&(&pc * qmm * &tc));
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shapes(j: usize, n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(j, n, |r, c| {
            ((r as f64 + 1.0) * (c as f64 + 0.7) * 0.9).sin() + 0.2 * (c == r) as u8 as f64
        })
    }

    #[test]
    fn exact_shapes_give_identity_on_the_retained_modes() {
        // j = 5 points, n = 7 truth modes, m = 4 aero modes: T's first m columns are I, P's first m rows are Φ_jᵀ(Φ_jᵀ)⁺ = I
        let phi = shapes(5, 7);
        let hat = phi.columns(0, 4).into_owned();
        let eq = Equivalence::new(&phi, &hat).unwrap();
        let t_m = eq.t.columns(0, 4).into_owned();
        assert!((t_m - DMatrix::<f64>::identity(4, 4)).norm() < 1e-12);
        let p_m = eq.p.rows(0, 4).into_owned();
        assert!((p_m - DMatrix::<f64>::identity(4, 4)).norm() < 1e-12);
        // eq 27 as printed: (Φ_jᵀΦ_j)⁻¹Φ_jᵀ
        let printed = (hat.transpose() * &hat).try_inverse().unwrap() * hat.transpose();
        assert!((&eq.estimator - printed).norm() < 1e-12);
    }

    #[test]
    fn at_j_equal_m_eq_28_as_printed_coincides() {
        let phi = shapes(4, 6);
        let hat = phi.columns(0, 4).into_owned();
        let eq = Equivalence::new(&phi, &hat).unwrap();
        // eq 28 as printed, f = [Φ_j Φ_jᵀ]⁻¹ Φ_j f̄ (Φ_j: j × m), needs j ≤ m; at j = m it is (Φ_jᵀ)⁻¹
        let printed = (&hat * hat.transpose()).try_inverse().unwrap() * &hat;
        assert!((&eq.force_map - printed).norm() < 1e-10 * eq.force_map.norm());
        // and the applied forces reproduce the asked generalised forces: Φ_jᵀ f = f̄
        assert!((hat.transpose() * &eq.force_map - DMatrix::<f64>::identity(4, 4)).norm() < 1e-10);
    }

    #[test]
    fn too_many_modes_and_ill_conditioned_points_are_errors() {
        let phi = shapes(3, 6);
        let e = Equivalence::new(&phi, &phi.columns(0, 4).into_owned())
            .unwrap_err()
            .to_string();
        assert!(e.contains("loop.modes = 4") && e.contains("3 points"), "{e}");
        let mut bad = phi.columns(0, 2).into_owned();
        let c0 = bad.column(0).into_owned();
        bad.set_column(1, &(c0 * 2.0));
        bad[(0, 1)] += 1e-9;
        let e = Equivalence::new(&phi, &bad).unwrap_err().to_string();
        assert!(e.contains("cond(Φ̂_j)"), "{e}");
    }
}
