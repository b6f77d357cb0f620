//! The standard assumptions of the H∞ output-feedback problem (Glover-Doyle 1988, DGKF 1989),
//! each checked with a message that says which one fails and what to change.
//!
//!   (A1) (A, B₂) stabilisable and (C₂, A) detectable;
//!   (A2) D₁₂ full column rank, D₂₁ full row rank;
//!   (A3) [A − jωI, B₂; C₁, D₁₂] full column rank for all ω;
//!   (A4) [A − jωI, B₁; C₂, D₂₁] full row rank for all ω.
//! A3/A4 are checked (after normalisation) as "the γ → ∞ Hamiltonians have no imaginary-axis
//! eigenvalues", which is equivalent given A1-A2.

use super::bounded;
use crate::linalg::{self, EigenError};
use nalgebra::{Complex, DMatrix};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AssumptionError {
    #[error("sizes: {0}")]
    Sizes(String),
    #[error("the augmented plant's {matrix}[{row}, {col}] is {value}: a plant or weight entry is not finite; check the rig parameters and the [control] weights")]
    NotFinite {
        matrix: &'static str,
        row: usize,
        col: usize,
        value: f64,
    },
    #[error(
        "assumption A2 fails: D12 (feedthrough from the control voltages u to z) has rank {rank} < {needed}: {hint}"
    )]
    D12Rank { rank: usize, needed: usize, hint: String },
    #[error("assumption A2 fails: D21 (feedthrough from the references w to the measured error) has rank {rank} < {needed}: {hint}")]
    D21Rank { rank: usize, needed: usize, hint: String },
    #[error("assumption A1 fails: the mode at s = {re:.4e}{im:+.4e}i ({hz:.4} Hz) is not stabilisable from the voltages u: {hint}")]
    NotStabilisable { re: f64, im: f64, hz: f64, hint: String },
    #[error("assumption A1 fails: the mode at s = {re:.4e}{im:+.4e}i ({hz:.4} Hz) is not detectable from the measured error: {hint}")]
    NotDetectable { re: f64, im: f64, hz: f64, hint: String },
    #[error("assumption {which} fails: {matrix} loses rank at ω = {omega:.4e} rad/s ({hz:.4} Hz): {hint}")]
    ImaginaryAxisZero {
        which: &'static str,
        matrix: &'static str,
        omega: f64,
        hz: f64,
        hint: String,
    },
    #[error("checking the H∞ assumptions: {0}")]
    Eigen(#[from] EigenError),
}

fn to_c(m: &DMatrix<f64>) -> DMatrix<Complex<f64>> {
    m.map(|v| Complex::new(v, 0.0))
}

/// Numerical rank with a relative tolerance (bounded SVD).
pub fn rank(m: &DMatrix<f64>, rtol: f64) -> Result<usize, EigenError> {
    complex_rank(&to_c(m), rtol)
}

fn complex_rank(m: &DMatrix<Complex<f64>>, rtol: f64) -> Result<usize, EigenError> {
    let sv = bounded::singular_values(m, "rank test")?;
    let top = sv.iter().cloned().fold(0.0, f64::max);
    Ok(sv.iter().filter(|s| **s > rtol * top.max(f64::MIN_POSITIVE)).count())
}

/// Eigenvalues of A that are not strictly stable (Re ≥ −1e-9·|λ|max).
fn marginal_or_unstable(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, EigenError> {
    if a.is_empty() {
        return Ok(vec![]);
    }
    let ev = linalg::eigenvalues(a, "augmented plant A")?;
    let scale = ev.iter().map(|z| z.norm()).fold(1.0, f64::max);
    Ok(ev
        .iter()
        .copied()
        .filter(|z| z.re >= -1e-9 * scale && z.im >= 0.0)
        .collect())
}

/// A1 and A2 on the plant partitioned by n_w disturbances and n_z performance outputs.
pub fn check_plant(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    n_w: usize,
    n_z: usize,
) -> Result<(), AssumptionError> {
    let n = a.nrows();
    for (name, m) in [("A", a), ("B", b), ("C", c), ("D", d)] {
        if let Some(i) = m.iter().position(|v| !v.is_finite()) {
            return Err(AssumptionError::NotFinite {
                matrix: name,
                row: i % m.nrows(),
                col: i / m.nrows(),
                value: m[i],
            });
        }
    }
    if n_w >= b.ncols() || n_z >= c.nrows() {
        return Err(AssumptionError::Sizes(format!(
            "the plant has {} inputs and {} outputs; {} disturbances and {} performance outputs leave no control or measurement",
            b.ncols(),
            c.nrows(),
            n_w,
            n_z
        )));
    }
    let n_u = b.ncols() - n_w;
    let n_y = c.nrows() - n_z;
    let d12 = d.view((0, n_w), (n_z, n_u)).clone_owned();
    let d21 = d.view((n_z, 0), (n_y, n_w)).clone_owned();
    let r12 = rank(&d12, 1e-10)?;
    if r12 < n_u {
        return Err(AssumptionError::D12Rank {
            rank: r12,
            needed: n_u,
            hint: "give every control channel a control weight W_U with a nonzero high-frequency gain \
                   (a strictly proper W_U, or none, makes the problem singular)"
                .into(),
        });
    }
    let r21 = rank(&d21, 1e-10)?;
    if r21 < n_y {
        return Err(AssumptionError::D21Rank {
            rank: r21,
            needed: n_y,
            hint: "every measured error must see its reference (or noise) directly; in mixed sensitivity D21 = I"
                .into(),
        });
    }
    let b2 = b.columns(n_w, n_u).clone_owned();
    let c2 = c.rows(n_z, n_y).clone_owned();
    for lam in marginal_or_unstable(a)? {
        let mut m = to_c(a);
        for i in 0..n {
            m[(i, i)] -= lam;
        }
        let mut ab = DMatrix::zeros(n, n + n_u);
        ab.view_mut((0, 0), (n, n)).copy_from(&m);
        ab.view_mut((0, n), (n, n_u)).copy_from(&to_c(&b2));
        let hz = lam.im / (2.0 * std::f64::consts::PI);
        if complex_rank(&ab, 1e-10)? < n {
            return Err(AssumptionError::NotStabilisable {
                re: lam.re,
                im: lam.im,
                hz,
                hint: "no exciter moves this mode (undamped, or with a node at every exciter point): add damping \
                       (structure.damping_ratio), move an exciter, or drop the mode (structure.n_modes)"
                    .into(),
            });
        }
        let mut ac = DMatrix::zeros(n + n_y, n);
        ac.view_mut((0, 0), (n, n)).copy_from(&m);
        ac.view_mut((n, 0), (n_y, n)).copy_from(&to_c(&c2));
        if complex_rank(&ac, 1e-10)? < n {
            return Err(AssumptionError::NotDetectable {
                re: lam.re,
                im: lam.im,
                hz,
                hint: "no force transducer sees this mode: add damping (structure.damping_ratio), move an exciter, or \
                       drop the mode (structure.n_modes)"
                    .into(),
            });
        }
    }
    Ok(())
}

/// Imaginary parts (ω ≥ 0) of the eigenvalues of `h` within 1e-8·‖λ‖max of the imaginary axis.
pub fn imaginary_axis_eigenvalues(h: &DMatrix<f64>) -> Result<Vec<f64>, EigenError> {
    let ev = linalg::eigenvalues(h, "Hamiltonian of the assumption test")?;
    let scale = ev.iter().map(|z| z.norm()).fold(1.0, f64::max);
    let mut w: Vec<f64> = ev
        .iter()
        .filter(|z| z.re.abs() <= 1e-8 * scale.max(z.norm()) && z.im >= 0.0)
        .map(|z| z.im)
        .collect();
    w.sort_by(|a, b| a.total_cmp(b));
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uncontrollable_integrator_is_named() {
        // ẋ₁ = 0 (uncontrolled integrator), ẋ₂ = −x₂ + u; z = [x₁ + x₂; u], y = x₁ + x₂ + w.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, -1.0]);
        let b = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1.0]);
        let c = DMatrix::from_row_slice(3, 2, &[1.0, 1.0, 0.0, 0.0, 1.0, 1.0]);
        let d = DMatrix::from_row_slice(3, 2, &[0.0, 0.0, 0.0, 1.0, 1.0, 0.0]);
        let e = check_plant(&a, &b, &c, &d, 1, 2).unwrap_err();
        assert!(matches!(e, AssumptionError::NotStabilisable { .. }), "{e}");
        assert!(e.to_string().contains("A1"));
    }

    #[test]
    fn missing_control_weight_is_a_d12_rank_error() {
        let a = DMatrix::from_row_slice(1, 1, &[-1.0]);
        let b = DMatrix::from_row_slice(1, 2, &[0.0, 1.0]);
        let c = DMatrix::from_row_slice(2, 1, &[1.0, -1.0]);
        let d = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 1.0, 0.0]);
        let e = check_plant(&a, &b, &c, &d, 1, 1).unwrap_err();
        assert!(matches!(e, AssumptionError::D12Rank { rank: 0, needed: 1, .. }), "{e}");
        assert!(e.to_string().contains("W_U"));
    }
}
