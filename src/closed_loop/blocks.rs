//! The loop's other blocks as LTI systems: the truth structure driven by point forces (ideal actuation),
//! the band limit on the force references, and the delay compensation on the measured motion.

use crate::lti::StateSpace;
use nalgebra::DMatrix;

/// M q̈ + C q̇ + K q = Φ_jᵀ f: inputs the point forces f (j), outputs [U; U̇; Ü] (3j) at the points,
/// states [q; q̇]. The acceleration feeds the force through (Ü = Φ_j M⁻¹ Φ_jᵀ f + ...).
#[allow(non_snake_case)]
pub fn structure(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
    phi_j: &DMatrix<f64>,
) -> Result<StateSpace, String> {
    let n = m.nrows();
    let j = phi_j.nrows();
    let chol = m
        .clone()
        .cholesky()
        .ok_or_else(|| "the truth's modal mass matrix is not positive definite".to_string())?;
    let Minv_K = chol.solve(k);
    let Minv_C = chol.solve(c);
    let Minv_Pt = chol.solve(&phi_j.transpose());
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n)).copy_from(&(-&Minv_K));
    a.view_mut((n, n), (n, n)).copy_from(&(-&Minv_C));
    let mut b = DMatrix::zeros(2 * n, j);
    b.view_mut((n, 0), (n, j)).copy_from(&Minv_Pt);
    let mut cm = DMatrix::zeros(3 * j, 2 * n);
    cm.view_mut((0, 0), (j, n)).copy_from(phi_j);
    cm.view_mut((j, n), (j, n)).copy_from(phi_j);
    cm.view_mut((2 * j, 0), (j, n)).copy_from(&(-(phi_j * &Minv_K)));
    cm.view_mut((2 * j, n), (j, n)).copy_from(&(-(phi_j * &Minv_C)));
    let mut d = DMatrix::zeros(3 * j, j);
    d.view_mut((2 * j, 0), (j, j)).copy_from(&(phi_j * &Minv_Pt));
    StateSpace::new(a, b, cm, d)
}

/// Second-order Butterworth low-pass at `cutoff_hz` on each of `channels` channels (unit DC gain).
pub fn band_limit(cutoff_hz: f64, channels: usize) -> Result<StateSpace, String> {
    if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) {
        return Err(format!("band limit {cutoff_hz} Hz: must be finite and > 0"));
    }
    let w = 2.0 * std::f64::consts::PI * cutoff_hz;
    let one = StateSpace {
        a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -std::f64::consts::SQRT_2 * w]),
        b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        c: DMatrix::from_row_slice(1, 2, &[w * w, 0.0]),
        d: DMatrix::zeros(1, 1),
    };
    let mut out = StateSpace::gain(DMatrix::zeros(0, 0));
    for _ in 0..channels {
        out = out.append(&one);
    }
    Ok(out)
}

/// The force controller's one-sample latency as the continuous loop sees it: the Tustin image of z⁻¹,
/// (1 − s h/2)/(1 + s h/2) on each of `channels` channels (identity for h = 0). The loop's continuous
/// controller K is the one whose Tustin map is the discrete controller that runs; the same map takes the
/// extra sample to this all-pass. A Padé of e^{−sh} would instead delay K's response above the Nyquist
/// frequency, which the discrete controller does not have (K has modes there, see control::design).
pub fn tustin_delay(latency_s: f64, channels: usize) -> Result<StateSpace, String> {
    if !(latency_s.is_finite() && latency_s >= 0.0) {
        return Err(format!("latency {latency_s} s: must be finite and >= 0"));
    }
    if latency_s == 0.0 {
        return Ok(StateSpace::gain(DMatrix::identity(channels, channels)));
    }
    // (1 − sτ)/(1 + sτ) = −1 + (2/τ)/(s + 1/τ), τ = h/2
    let tau = 0.5 * latency_s;
    let one = StateSpace {
        a: DMatrix::from_element(1, 1, -1.0 / tau),
        b: DMatrix::from_element(1, 1, 1.0),
        c: DMatrix::from_element(1, 1, 2.0 / tau),
        d: DMatrix::from_element(1, 1, -1.0),
    };
    let mut out = StateSpace::gain(DMatrix::zeros(0, 0));
    for _ in 0..channels {
        out = out.append(&one);
    }
    Ok(out)
}

/// Delay compensation by Taylor extrapolation τ ahead of the measured motion (3j → 3j):
///   U ← U + τ U̇ + τ²/2 Ü,  U̇ ← U̇ + τ Ü,  Ü ← Ü.
pub fn extrapolation(tau_s: f64, j: usize) -> DMatrix<f64> {
    let mut g = DMatrix::identity(3 * j, 3 * j);
    for i in 0..j {
        g[(i, j + i)] = tau_s;
        g[(i, 2 * j + i)] = 0.5 * tau_s * tau_s;
        g[(j + i, 2 * j + i)] = tau_s;
    }
    g
}

/// Frequency response of the same pieces, for the frequency-domain loop: the band limit and the
/// extrapolation factor 1 + iωτ − (ωτ)²/2 (exact for U; the time loop extrapolates U̇ and Ü too).
pub fn band_limit_response(cutoff_hz: f64, omega: f64) -> crate::aero::C64 {
    let w = 2.0 * std::f64::consts::PI * cutoff_hz;
    let s = crate::aero::C64::new(0.0, omega);
    crate::aero::C64::from(w * w) / (s * s + s * (std::f64::consts::SQRT_2 * w) + w * w)
}

pub fn extrapolation_response(tau_s: f64, omega: f64) -> crate::aero::C64 {
    let x = omega * tau_s;
    crate::aero::C64::new(1.0 - 0.5 * x * x, x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Complex;

    #[test]
    fn one_mode_structure_is_the_textbook_receptance() {
        // m q̈ + c q̇ + k q = φ f, U = φ q: U/f = φ² / (k − ω² m + iωc); Ü = −ω² U
        let (m, c, k, phi) = (2.0, 0.3, 800.0, 0.7);
        let s = structure(
            &DMatrix::from_element(1, 1, m),
            &DMatrix::from_element(1, 1, c),
            &DMatrix::from_element(1, 1, k),
            &DMatrix::from_element(1, 1, phi),
        )
        .unwrap();
        let w = 13.0;
        let h = s.eval(Complex::new(0.0, w)).unwrap();
        let want = Complex::new(phi * phi, 0.0) / Complex::new(k - w * w * m, w * c);
        assert!((h[(0, 0)] - want).norm() < 1e-12 * want.norm());
        assert!((h[(1, 0)] - want * Complex::new(0.0, w)).norm() < 1e-10 * want.norm() * w);
        assert!((h[(2, 0)] + want * (w * w)).norm() < 1e-10 * want.norm() * w * w);
    }

    #[test]
    fn tustin_delay_is_the_bilinear_image_of_one_sample() {
        // z = e^{jωh} maps to s = (2/h)(z − 1)/(z + 1) = j (2/h) tan(ωh/2); there the all-pass is z⁻¹
        let h = 1e-4;
        let d = tustin_delay(h, 2).unwrap();
        for f_hz in [10.0, 1e3, 4e3] {
            let w = 2.0 * std::f64::consts::PI * f_hz;
            let s = Complex::new(0.0, 2.0 / h * (w * h / 2.0).tan());
            let g = d.eval(s).unwrap();
            let z_inv = Complex::from_polar(1.0, -w * h);
            assert!((g[(0, 0)] - z_inv).norm() < 1e-12 && (g[(1, 1)] - z_inv).norm() < 1e-12);
            assert!(g[(0, 1)].norm() < 1e-15);
        }
        assert_eq!(tustin_delay(0.0, 3).unwrap().n_states(), 0);
        assert!(tustin_delay(-1.0, 1).is_err());
    }

    #[test]
    fn band_limit_is_butterworth() {
        let f = band_limit(50.0, 1).unwrap();
        let w = 2.0 * std::f64::consts::PI * 50.0;
        let h = f.eval(Complex::new(0.0, w)).unwrap()[(0, 0)];
        assert!(
            (h.norm() - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12,
            "−3 dB at the cut-off"
        );
        assert!((h - band_limit_response(50.0, w)).norm() < 1e-12);
        assert!((f.eval(Complex::new(0.0, 0.0)).unwrap()[(0, 0)].re - 1.0).abs() < 1e-12);
    }
}
