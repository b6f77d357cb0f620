//! Exact zero-order-hold discretisation: with u held over one step h,
//! x_{k+1} = e^{Ah} x_k + (∫₀ʰ e^{Aτ} dτ) B u_k, both blocks of one matrix exponential
//! exp([[A, B], [0, 0]] h) (Van Loan).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiscreteStateSpace {
    pub step_s: f64,
    pub ad: DMatrix<f64>,
    pub bd: DMatrix<f64>,
    pub c: DMatrix<f64>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DiscretiseError {
    #[error("internal step {0} s must be finite and > 0")]
    BadStep(f64),
    #[error("matrix exponential of A·h is not finite (step {step_s} s too long for the rig's fastest pole, or A not finite?)")]
    NotFinite { step_s: f64 },
}

/// ZOH discretisation of (A, B, C) at step `step_s`.
pub fn zoh(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    step_s: f64,
) -> Result<DiscreteStateSpace, DiscretiseError> {
    if !(step_s.is_finite() && step_s > 0.0) {
        return Err(DiscretiseError::BadStep(step_s));
    }
    let (n, m) = (a.nrows(), b.ncols());
    let aug = augmented(a, b, step_s);
    if aug.iter().any(|v| !v.is_finite()) {
        return Err(DiscretiseError::NotFinite { step_s });
    }
    // balanced: the rig's states span many decades (see expm.rs)
    let e = super::expm::balanced_exp(&aug);
    if e.iter().any(|v| !v.is_finite()) {
        return Err(DiscretiseError::NotFinite { step_s });
    }
    Ok(DiscreteStateSpace {
        step_s,
        ad: e.view((0, 0), (n, n)).clone_owned(),
        bd: e.view((0, n), (n, m)).clone_owned(),
        c: c.clone(),
    })
}

/// [[A, B], [0, 0]] h, whose exponential holds A_d and B_d (Van Loan).
pub fn augmented(a: &DMatrix<f64>, b: &DMatrix<f64>, step_s: f64) -> DMatrix<f64> {
    let (n, m) = (a.nrows(), b.ncols());
    let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * step_s));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * step_s));
    aug
}

/// How many steps of `step` make `t`, if `t` is a whole multiple of it (to a relative 1e-9).
pub fn whole_steps(t: f64, step: f64) -> Option<u64> {
    if !(t.is_finite() && step.is_finite() && step > 0.0) {
        return None;
    }
    let n = (t / step).round();
    if (1.0..9.0e15).contains(&n) && (t - n * step).abs() <= 1e-9 * t.abs().max(step) {
        Some(n as u64)
    } else {
        None
    }
}

/// The map of `n` steps with the input held: (A_d^n, Σ_{i<n} A_d^i B_d), by binary powering
/// so a long communication step costs log₂ n matrix products once.
pub fn lift(ad: &DMatrix<f64>, bd: &DMatrix<f64>, n: u64) -> (DMatrix<f64>, DMatrix<f64>) {
    assert!(n >= 1, "lift needs at least one step");
    // (A_p, B_p) is the map of p steps; composing a then b: (A_b A_a, A_b B_a + B_b).
    let mut acc: Option<(DMatrix<f64>, DMatrix<f64>)> = None;
    let mut pow = (ad.clone(), bd.clone());
    let mut k = n;
    loop {
        if k & 1 == 1 {
            acc = Some(match acc {
                None => pow.clone(),
                Some((aa, ba)) => (&pow.0 * &aa, &pow.0 * &ba + &pow.1),
            });
        }
        k >>= 1;
        if k == 0 {
            break;
        }
        pow = (&pow.0 * &pow.0, &pow.0 * &pow.1 + &pow.1);
    }
    acc.expect("n >= 1")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_zoh_matches_closed_form() {
        // ẋ = −a x + b u: A_d = e^{−ah}, B_d = b (1 − e^{−ah}) / a.
        let (a, b, h) = (3.0, 2.0, 0.1);
        let d = zoh(
            &DMatrix::from_element(1, 1, -a),
            &DMatrix::from_element(1, 1, b),
            &DMatrix::identity(1, 1),
            h,
        )
        .unwrap();
        assert!((d.ad[(0, 0)] - (-a * h).exp()).abs() < 1e-14);
        assert!((d.bd[(0, 0)] - b * (1.0 - (-a * h).exp()) / a).abs() < 1e-14);
    }

    #[test]
    fn lifted_map_equals_repeated_steps_and_longer_zoh() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -40.0, -0.8]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let c = DMatrix::identity(2, 2);
        let h = 1e-3;
        let d = zoh(&a, &b, &c, h).unwrap();
        for n in [1u64, 2, 7, 64, 1000] {
            let (an, bn) = lift(&d.ad, &d.bd, n);
            let long = zoh(&a, &b, &c, h * n as f64).unwrap();
            assert!((&an - &long.ad).abs().max() < 1e-11, "A^n, n = {n}");
            assert!((&bn - &long.bd).abs().max() < 1e-11, "B_n, n = {n}");
        }
    }

    #[test]
    fn rejects_bad_step() {
        let a = DMatrix::<f64>::zeros(1, 1);
        assert_eq!(zoh(&a, &a, &a, 0.0).unwrap_err(), DiscretiseError::BadStep(0.0));
        assert!(zoh(&a, &a, &a, f64::NAN).is_err());
    }
}
