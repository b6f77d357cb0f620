//! A pure delay e^{−sτ} in continuous time as a diagonal Padé approximant (one per channel), for the
//! eigenvalues of a delayed loop; the time-domain loop delays exactly by a shift register instead.

use super::StateSpace;
use nalgebra::DMatrix;

/// Coefficients of the (N, N) Padé approximant of e^{−x}: numerator Σ c_k (−x)^k, denominator Σ c_k x^k,
/// c_k = (2N − k)! N! / ((2N)! k! (N − k)!).
fn pade_coefficients(order: usize) -> Vec<f64> {
    let mut c = vec![1.0; order + 1];
    for k in 1..=order {
        c[k] = c[k - 1] * (order + 1 - k) as f64 / (k as f64 * (2 * order + 1 - k) as f64);
    }
    c
}

/// Delay of `delay_s` seconds on each of `channels` channels, Padé order `order` (0 delay or order: identity).
/// Controllable canonical form per channel of (Σ c_k (−sτ)^k) / (Σ c_k (sτ)^k).
pub fn pade(delay_s: f64, order: usize, channels: usize) -> Result<StateSpace, String> {
    if !(delay_s.is_finite() && delay_s >= 0.0) {
        return Err(format!("delay {delay_s} s: must be finite and >= 0"));
    }
    if delay_s == 0.0 || order == 0 {
        return Ok(StateSpace::gain(DMatrix::identity(channels, channels)));
    }
    let c = pade_coefficients(order);
    let n = order;
    // realised in σ = sτ, where the coefficients are O(1) (in s they span τ^n, and the companion matrix's
    // eigenvalues would be noise), then A and B scaled by 1/τ: H(s) = C (sτ I − A_σ)⁻¹ B_σ + D.
    let den: Vec<f64> = (0..=n).map(|k| c[k] / c[n]).collect();
    let num: Vec<f64> = (0..=n).map(|k| c[k] * (-1f64).powi(k as i32) / c[n]).collect();
    // H = num/den = d + (num − d den)/den with d = num_n (den_n = 1)
    let d = num[n];
    let mut a = DMatrix::zeros(n, n);
    for i in 0..n - 1 {
        a[(i, i + 1)] = 1.0 / delay_s;
    }
    for k in 0..n {
        a[(n - 1, k)] = -den[k] / delay_s;
    }
    let mut b = DMatrix::zeros(n, 1);
    b[(n - 1, 0)] = 1.0 / delay_s;
    let cm = DMatrix::from_fn(1, n, |_, k| num[k] - d * den[k]);
    let one = StateSpace {
        a,
        b,
        c: cm,
        d: DMatrix::from_element(1, 1, d),
    };
    let mut out = StateSpace::gain(DMatrix::zeros(0, 0));
    for _ in 0..channels {
        out = out.append(&one);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Complex;

    #[test]
    fn unit_gain_and_the_phase_of_a_delay_in_band() {
        let tau = 2e-3;
        let d = pade(tau, 4, 2).unwrap();
        assert_eq!(d.n_states(), 8);
        for f_hz in [1.0, 10.0, 50.0, 100.0] {
            let w = 2.0 * std::f64::consts::PI * f_hz;
            let h = d.eval(Complex::new(0.0, w)).unwrap();
            assert!((h[(0, 0)].norm() - 1.0).abs() < 1e-10, "all-pass at {f_hz} Hz");
            // 4th-order Padé: phase error below 1e-6 rad for ωτ ≤ 1.3
            let want = Complex::from_polar(1.0, -w * tau);
            assert!((h[(1, 1)] - want).norm() < 1e-6, "{f_hz} Hz: {} vs {want}", h[(1, 1)]);
            assert!(h[(0, 1)].norm() < 1e-15);
        }
        // first order: (1 − sτ/2)/(1 + sτ/2), pole at −2/τ
        let d1 = pade(tau, 1, 1).unwrap();
        assert!((d1.a[(0, 0)] + 2.0 / tau).abs() < 1e-9);
        assert!(pade(-1.0, 2, 1).is_err());
    }
}
