//! The Eigensystem Realization Algorithm (Juang and Pappa, "An eigensystem realization algorithm for modal
//! parameter identification and model reduction", J. Guidance, 1985) on a sequence of p × q Markov-like
//! blocks Y_k = C A^k G: a free decay (q = 1, G = x₀) or output correlations R_k = E[y_{t+k} y_tᵀ]
//! (q = p, G = E[x_{t+1} y_tᵀ]: covariance-driven stochastic subspace identification).
//!
//! H₀ = [Y_{i+j}] (r block rows, c block columns) = U Σ Vᵀ, truncated to order n;
//! A = Σ^{-1/2} Uᵀ H₁ V Σ^{-1/2}, C = (U Σ^{1/2}) rows 0..p, G = (Σ^{1/2} Vᵀ) columns 0..q.

use super::{invalid, IdentifyError};
use nalgebra::{Complex, DMatrix};

/// A realised discrete model: its eigenvalues z, with the mode shape (C ψ at the p outputs) and the
/// modal participation (|ψ⁻¹ G| summed over the q columns) of each.
#[derive(Debug, Clone)]
pub struct Realisation {
    pub z: Vec<Complex<f64>>,
    pub shapes: Vec<Vec<Complex<f64>>>,
    pub participation: Vec<f64>,
    /// Singular values of H₀ (all of them: the order's choice can be judged).
    pub singular_values: Vec<f64>,
}

/// Singular values this many times the Hankel matrix's noise floor count as signal (`era_up_to`).
const SIGNAL_OVER_FLOOR: f64 = 1e3;

/// ERA on `blocks` (each p × q, k = 0, 1, ...), with `rows` block rows and model order `order`.
pub fn era(blocks: &[DMatrix<f64>], rows: usize, order: usize) -> Result<Realisation, IdentifyError> {
    era_up_to(blocks, rows, order, order)
}

/// ERA of order `order`, or higher, up to `cap`, where the record carries more signal than `order` holds.
/// The noise floor is the median of the smaller half of H₀'s singular values, and a singular value
/// SIGNAL_OVER_FLOOR above it is signal. With sensor noise (even 0.1 %) nothing passes so high above the
/// floor beyond a few values and the order stays `order`; a noise-free record's floor is round-off and
/// its order rises to the signal's.
pub fn era_up_to(blocks: &[DMatrix<f64>], rows: usize, order: usize, cap: usize) -> Result<Realisation, IdentifyError> {
    Ok(era_checked(blocks, rows, order, cap, None)?.0)
}

/// `era_up_to`, and with `check_step` also the realisation `check_step` orders higher from the same SVD
/// (the stability check of a forced record's modes).
pub fn era_checked(
    blocks: &[DMatrix<f64>],
    rows: usize,
    order: usize,
    cap: usize,
    check_step: Option<usize>,
) -> Result<(Realisation, Option<Realisation>), IdentifyError> {
    let (p, q) = blocks
        .first()
        .map(|b| b.shape())
        .ok_or_else(|| invalid("record", "empty", "no samples to identify from"))?;
    if rows < 2 {
        return Err(invalid("era.rows", rows, "needs at least 2 block rows"));
    }
    // as many block columns as the record allows after the shift (H₁ needs one block more)
    let cols = blocks.len().saturating_sub(rows);
    if cols * q < order || rows * p < order || order == 0 {
        return Err(invalid(
            "record",
            format!("{} samples", blocks.len()),
            format!("too short for a model of order {order} with {rows} block rows"),
        ));
    }
    let hankel = |shift: usize| {
        let mut h = DMatrix::zeros(rows * p, cols * q);
        for i in 0..rows {
            for j in 0..cols {
                h.view_mut((i * p, j * q), (p, q)).copy_from(&blocks[i + j + shift]);
            }
        }
        h
    };
    let (h0, h1) = (hankel(0), hankel(1));
    if h0.iter().any(|v| !v.is_finite()) {
        return Err(invalid("record", "NaN or infinite", "every sample must be finite"));
    }
    let svd = h0.svd(true, true);
    let (u, vt) = match (svd.u, svd.v_t) {
        (Some(u), Some(vt)) => (u, vt),
        _ => return Err(IdentifyError::Numerical("the SVD of the Hankel matrix failed".into())),
    };
    // nalgebra's SVD is not sorted: order the singular triplets by decreasing σ
    let mut idx: Vec<usize> = (0..svd.singular_values.len()).collect();
    idx.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let sv: Vec<f64> = idx.iter().map(|&i| svd.singular_values[i]).collect();
    let cap = cap.min(rows * p).min(cols * q).max(order);
    let floor = sv[sv.len() / 2 + (sv.len() - sv.len() / 2) / 2];
    let signal = sv.iter().filter(|&&x| x > SIGNAL_OVER_FLOOR * floor).count();
    let n = signal
        .clamp(order, cap)
        .min(sv.iter().filter(|s| **s > sv[0] * 1e-13).count());
    let f = Factored {
        p,
        q,
        u,
        vt,
        idx,
        sv,
        h1,
    };
    let first = realise(&f, n)?;
    let higher = match check_step {
        Some(step) => Some(realise(
            &f,
            (n + step).min(f.sv.iter().filter(|s| **s > f.sv[0] * 1e-13).count()),
        )?),
        None => None,
    };
    Ok((first, higher))
}

/// The eigenvector of `a` for its eigenvalue `z` by the project's inverse iteration
/// (`lti::modal::eigenvector`: one LU per root, a tenth of the SVD's cost, which took half of a
/// random-forcing campaign), accepted when its residual is at round-off; None otherwise (then
/// `null_vector`).
/// `ac` is `a` as complex, for the residual.
fn inverse_iteration(
    a: &DMatrix<f64>,
    ac: &DMatrix<Complex<f64>>,
    z: Complex<f64>,
    index: usize,
) -> Option<nalgebra::DVector<Complex<f64>>> {
    let x = crate::lti::modal::eigenvector(a, z, index)?;
    let residual = (ac * &x - &x * z).norm();
    (residual <= 1e-6 * a.norm().max(1.0)).then_some(x)
}

/// The eigenvector of `a` for `z` as the null vector of A − zI: the right singular vector of its smallest
/// singular value.
fn null_vector(a: &DMatrix<Complex<f64>>, z: Complex<f64>) -> Result<nalgebra::DVector<Complex<f64>>, IdentifyError> {
    let n = a.nrows();
    let s = (a - DMatrix::<Complex<f64>>::identity(n, n) * z).svd(false, true);
    let vt = s
        .v_t
        .ok_or_else(|| IdentifyError::Numerical("eigenvector SVD failed".into()))?;
    let last = (0..s.singular_values.len())
        .min_by(|&x, &y| s.singular_values[x].total_cmp(&s.singular_values[y]))
        .unwrap_or(0);
    Ok(vt.row(last).adjoint())
}

/// The Hankel matrix's SVD (sorted by `idx`) and its shifted copy: every order is realised from them.
struct Factored {
    p: usize,
    q: usize,
    u: DMatrix<f64>,
    vt: DMatrix<f64>,
    idx: Vec<usize>,
    sv: Vec<f64>,
    h1: DMatrix<f64>,
}

/// The realisation of order `n` from the factored Hankel matrices.
fn realise(f: &Factored, n: usize) -> Result<Realisation, IdentifyError> {
    let (p, q, u, vt, idx, sv, h1) = (f.p, f.q, &f.u, &f.vt, &f.idx, f.sv.clone(), &f.h1);
    let (rp, cq) = (u.nrows(), vt.ncols());
    if n == 0 {
        return Err(invalid(
            "record",
            "all zero",
            "the response is zero: nothing to identify",
        ));
    }
    let un = DMatrix::from_fn(rp, n, |r, c| u[(r, idx[c])]);
    let vn = DMatrix::from_fn(cq, n, |r, c| vt[(idx[c], r)]);
    let s_half_inv = DMatrix::from_fn(n, n, |r, c| if r == c { 1.0 / sv[r].sqrt() } else { 0.0 });
    let s_half = DMatrix::from_fn(n, n, |r, c| if r == c { sv[r].sqrt() } else { 0.0 });
    let a = &s_half_inv * un.transpose() * h1 * &vn * &s_half_inv;
    let c = (&un * &s_half).rows(0, p).into_owned();
    let g = (&s_half * vn.transpose()).columns(0, q).into_owned();
    // bounded and NaN-checked (crate::linalg): nalgebra's own iteration spins forever on a NaN
    let eig =
        crate::linalg::eigenvalues(&a, "the ERA state matrix").map_err(|e| IdentifyError::Numerical(e.to_string()))?;
    // eigenvectors: the null space of (A − zI) by the SVD's smallest singular vector
    let ac = a.map(|v| Complex::new(v, 0.0));
    let cc = c.map(|v| Complex::new(v, 0.0));
    let gc = g.map(|v| Complex::new(v, 0.0));
    let mut shapes = Vec::with_capacity(n);
    let mut participation = Vec::with_capacity(n);
    let mut vecs = DMatrix::<Complex<f64>>::zeros(n, n);
    for (k, z) in eig.iter().enumerate() {
        let psi = match inverse_iteration(&a, &ac, *z, k) {
            Some(v) => v,
            None => null_vector(&ac, *z)?,
        };
        vecs.set_column(k, &psi);
    }
    let left = vecs.clone().try_inverse();
    for k in 0..n {
        let psi = vecs.column(k);
        let shape = &cc * psi;
        shapes.push(shape.iter().cloned().collect());
        let part = match &left {
            Some(li) => (li.row(k) * &gc).iter().map(|x| x.norm()).sum::<f64>() * shape.norm(),
            None => shape.norm(),
        };
        participation.push(part);
    }
    Ok(Realisation {
        z: eig,
        shapes,
        participation,
        singular_values: sv,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two damped modes sampled exactly: ERA returns their discrete poles z = e^{sΔt} to round-off.
    #[test]
    fn era_recovers_two_modes_of_a_sampled_decay() {
        let dt = 0.01;
        let s = [
            Complex::new(-0.3, 2.0 * std::f64::consts::PI * 3.0),
            Complex::new(-0.1, 2.0 * std::f64::consts::PI * 7.0),
        ];
        let blocks: Vec<DMatrix<f64>> = (0..200)
            .map(|k| {
                let t = k as f64 * dt;
                let m1 = (s[0] * t).exp().re;
                let m2 = (s[1] * t).exp().im;
                DMatrix::from_column_slice(2, 1, &[m1 + 0.5 * m2, 0.3 * m1 - m2])
            })
            .collect();
        let r = era(&blocks, 20, 4).unwrap();
        for sk in s {
            let z = (sk * dt).exp();
            let best = r.z.iter().map(|zi| (zi - z).norm()).fold(f64::INFINITY, f64::min);
            assert!(best < 1e-9, "pole {sk} not found: {:?}", r.z);
        }
    }
}
