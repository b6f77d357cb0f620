//! Input-output identification of a forced record, the forces known (random forcing added to the force
//! references): a least-squares ARX model
//!   y_k = Σ_{i=1..P} α_i y_{k−i} + Σ_{i=1..P} β_i u_{k−i}
//! (no feed-through: a displacement sampled at t_k does not see the force held from t_k), its system Markov
//! parameters h_k = β_k + Σ_{i=1..min(k−1,P)} α_i h_{k−i} (the impulse response of the forces to the
//! points), and ERA on them: observer/Kalman filter identification (OKID; Juang, Phan, Horta and Longman,
//! J. Guidance 1993). Sensor noise is uncorrelated with the forces, so it does not bias h as it biases an
//! output-only fit; the ARX order absorbs the noise's own dynamics through the loop.

use super::{invalid, IdentifyError};
use nalgebra::DMatrix;

/// The first `n_markov` Markov parameters h_1, h_2, ... (each p × q) of the ARX model of order `order`
/// fitted to outputs `y` (p per sample) and inputs `u` (q per sample), both sampled at the same instants.
pub fn markov_parameters(
    y: &[f64],
    u: &[f64],
    p: usize,
    q: usize,
    order: usize,
    n_markov: usize,
) -> Result<Vec<DMatrix<f64>>, IdentifyError> {
    let n = y.len() / p.max(1);
    if p == 0 || q == 0 || y.len() != n * p || u.len() != n * q {
        return Err(invalid(
            "record",
            format!("{} outputs, {} inputs", y.len(), u.len()),
            "outputs and inputs must have the same samples",
        ));
    }
    let width = order * (p + q);
    let rows = n.saturating_sub(order);
    if order == 0 || rows < 2 * width {
        return Err(invalid(
            "record",
            format!("{n} samples"),
            format!(
                "too short for an ARX model of order {order} ({width} parameters per point): a longer record (dwt test --record-s) or fewer replicates"
            ),
        ));
    }
    // normal equations of the regression, accumulated row by row (the regressor matrix is never built)
    let mut gram = DMatrix::<f64>::zeros(width, width);
    let mut rhs = DMatrix::<f64>::zeros(width, p);
    let mut phi = vec![0.0; width];
    for k in order..n {
        for i in 1..=order {
            phi[(i - 1) * p..i * p].copy_from_slice(&y[(k - i) * p..(k - i + 1) * p]);
            let o = order * p + (i - 1) * q;
            phi[o..o + q].copy_from_slice(&u[(k - i) * q..(k - i + 1) * q]);
        }
        let yk = &y[k * p..(k + 1) * p];
        for a in 0..width {
            let pa = phi[a];
            if pa == 0.0 {
                continue;
            }
            for b in a..width {
                gram[(a, b)] += pa * phi[b];
            }
            for (c, v) in yk.iter().enumerate() {
                rhs[(a, c)] += pa * v;
            }
        }
    }
    for a in 0..width {
        for b in 0..a {
            gram[(a, b)] = gram[(b, a)];
        }
    }
    if gram.iter().chain(rhs.iter()).any(|v| !v.is_finite()) {
        return Err(invalid("record", "NaN or infinite", "every sample must be finite"));
    }
    // Θ (width × p): rows α_1ᵀ..α_Pᵀ then β_1ᵀ..β_Pᵀ, stacked as the regressor
    let theta = match gram.clone().cholesky() {
        Some(c) => c.solve(&rhs),
        None => gram
            .svd(true, true)
            .solve(&rhs, 1e-12)
            .map_err(|e| IdentifyError::Numerical(format!("the ARX least squares: {e}")))?,
    };
    let alpha: Vec<DMatrix<f64>> = (0..order).map(|i| theta.rows(i * p, p).transpose()).collect();
    let beta: Vec<DMatrix<f64>> = (0..order)
        .map(|i| theta.rows(order * p + i * q, q).transpose())
        .collect();
    let mut h: Vec<DMatrix<f64>> = Vec::with_capacity(n_markov);
    for k in 1..=n_markov {
        let mut hk = if k <= order {
            beta[k - 1].clone()
        } else {
            DMatrix::zeros(p, q)
        };
        for i in 1..=order.min(k - 1) {
            hk += &alpha[i - 1] * &h[k - i - 1];
        }
        h.push(hk);
    }
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    #[test]
    fn markov_parameters_of_a_known_system_come_back() {
        // x_{k+1} = A x_k + B u_k, y_k = C x_k: two outputs, one input, a lightly damped pair and a real pole
        let a = DMatrix::from_row_slice(3, 3, &[0.95, 0.2, 0.0, -0.2, 0.95, 0.0, 0.0, 0.0, 0.5]);
        let b = DMatrix::from_row_slice(3, 1, &[1.0, 0.0, 0.5]);
        let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, -1.0]);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = 2000;
        let mut x = DMatrix::<f64>::zeros(3, 1);
        let (mut y, mut u) = (Vec::new(), Vec::new());
        for _ in 0..n {
            let uk: f64 = StandardNormal.sample(&mut rng);
            y.extend((&c * &x).iter());
            u.push(uk);
            x = &a * &x + &b * uk;
        }
        let h = markov_parameters(&y, &u, 2, 1, 4, 10).unwrap();
        let mut ak = DMatrix::<f64>::identity(3, 3);
        for hk in &h {
            let want = &c * &ak * &b;
            assert!((hk - &want).norm() < 1e-9 * want.norm().max(1.0), "{hk} vs {want}");
            ak = &a * ak;
        }
    }

    #[test]
    fn a_short_or_mismatched_record_is_refused() {
        assert!(markov_parameters(&[0.0; 10], &[0.0; 10], 1, 1, 8, 4).is_err());
        assert!(markov_parameters(&[0.0; 10], &[0.0; 9], 1, 1, 1, 4).is_err());
    }
}
