//! Analog Butterworth band-pass filters as cascades of second-order sections.
//!
//! An order-N low-pass prototype (poles p_k = e^{iπ(2k+N+1)/(2N)}, unit DC gain) maps to a band-pass
//! of order 2N by s → (s² + ω₀²)/(B s), ω₀ = √(ω₁ω₂), B = ω₂ − ω₁. Each prototype pole gives the two
//! band-pass poles of s² − p_k B s + ω₀² = 0 and the numerator is (B s)^N. The paper's W_P
//! (Sect. 4.3) is "an eighth-order Butterworth band-pass 5-20 Hz with gain 10": total order 8, N = 4.

use super::ss::StateSpace;
use nalgebra::{Complex, DMatrix};

/// One section g·ω s / (s² + 2ζω s + ω²) realised with states scaled by ω (well conditioned):
/// ẋ₁ = ω x₂, ẋ₂ = −ω x₁ − 2ζω x₂ + ω u, y = g x₂.
fn section(omega: f64, zeta: f64, g: f64) -> StateSpace {
    StateSpace {
        a: DMatrix::from_row_slice(2, 2, &[0.0, omega, -omega, -2.0 * zeta * omega]),
        b: DMatrix::from_row_slice(2, 1, &[0.0, omega]),
        c: DMatrix::from_row_slice(1, 2, &[0.0, g]),
        d: DMatrix::zeros(1, 1),
    }
}

/// Band-pass of total order `order` (even, ≥ 2) between `f_lo_hz` and `f_hi_hz` with gain
/// `gain` at the geometric band centre (the Butterworth passband gain).
pub fn bandpass(order: usize, f_lo_hz: f64, f_hi_hz: f64, gain: f64) -> Result<StateSpace, String> {
    if order < 2 || !order.is_multiple_of(2) {
        return Err(format!(
            "order {order} must be even and >= 2 (a band-pass has twice the prototype order)"
        ));
    }
    if !(f_lo_hz.is_finite() && f_hi_hz.is_finite() && f_lo_hz > 0.0 && f_hi_hz > f_lo_hz) {
        return Err(format!("band [{f_lo_hz}, {f_hi_hz}] Hz must satisfy 0 < low < high"));
    }
    if !(gain.is_finite() && gain > 0.0) {
        return Err(format!("gain {gain} must be finite and > 0"));
    }
    let n = order / 2;
    let tau = 2.0 * std::f64::consts::PI;
    let (w1, w2) = (tau * f_lo_hz, tau * f_hi_hz);
    let w0 = (w1 * w2).sqrt();
    let bw = w2 - w1;
    // Band-pass poles: roots of s² − p B s + ω₀² for every prototype pole p.
    let mut poles: Vec<Complex<f64>> = Vec::with_capacity(order);
    for k in 0..n {
        let th = std::f64::consts::PI * (2 * k + n + 1) as f64 / (2 * n) as f64;
        let p = Complex::from_polar(1.0, th);
        let pb = p * bw;
        let disc = (pb * pb - Complex::new(4.0 * w0 * w0, 0.0)).sqrt();
        poles.push((pb + disc) / 2.0);
        poles.push((pb - disc) / 2.0);
    }
    // Pair into real second-order factors: complex poles with their conjugates, real poles two by two.
    let tol = 1e-9 * w0;
    let mut factors: Vec<(f64, f64)> = Vec::new(); // (ω, ζ)
    let mut reals: Vec<f64> = Vec::new();
    for z in &poles {
        if z.im > tol {
            factors.push((z.norm(), -z.re / z.norm()));
        } else if z.im.abs() <= tol {
            reals.push(z.re);
        }
    }
    reals.sort_by(|a, b| a.total_cmp(b));
    for pair in reals.chunks(2) {
        let (r1, r2) = (pair[0], pair[1]);
        let om = (r1 * r2).sqrt();
        factors.push((om, -(r1 + r2) / (2.0 * om)));
    }
    if factors.len() != n {
        return Err(format!(
            "internal: {} second-order sections for order {order}",
            factors.len()
        ));
    }
    // Each section g s ω/(s² + 2ζωs + ω²) with g = 2ζ peaks at 1; the product has the right shape,
    // then one scalar sets the gain at ω₀ exactly.
    let mut sys = section(factors[0].0, factors[0].1, 2.0 * factors[0].1);
    for &(om, z) in &factors[1..] {
        sys = sys.then(&section(om, z, 2.0 * z));
    }
    let h0 = sys
        .eval(Complex::new(0.0, w0))
        .ok_or("internal: band-pass singular at its centre")?[(0, 0)]
        .norm();
    sys.c *= gain / h0;
    Ok(sys)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mag(sys: &StateSpace, f: f64) -> f64 {
        sys.eval(Complex::new(0.0, 2.0 * std::f64::consts::PI * f)).unwrap()[(0, 0)].norm()
    }

    #[test]
    fn eighth_order_bandpass_has_butterworth_magnitude() {
        // |H(jω)|² = g² / (1 + ((ω² − ω₀²)/(B ω))^{2N}), N = 4.
        let sys = bandpass(8, 5.0, 20.0, 10.0).unwrap();
        assert_eq!(sys.n_states(), 8);
        assert!(sys.spectral_abscissa().unwrap() < 0.0);
        let tau = 2.0 * std::f64::consts::PI;
        let (w1, w2) = (tau * 5.0, tau * 20.0);
        let (w0, bw) = ((w1 * w2).sqrt(), w2 - w1);
        for f in [0.5, 2.0, 5.0, 7.3, 10.0, 14.0, 20.0, 35.0, 200.0] {
            let w = tau * f;
            let x = (w * w - w0 * w0) / (bw * w);
            let want = 10.0 / (1.0 + x.powi(8)).sqrt();
            let got = mag(&sys, f);
            assert!((got - want).abs() < 1e-9 * 10.0, "f = {f}: {got} vs {want}");
        }
        // −3 dB at the band edges.
        assert!((mag(&sys, 5.0) - 10.0 / 2f64.sqrt()).abs() < 1e-8);
    }

    #[test]
    fn rejects_odd_order_and_bad_band() {
        assert!(bandpass(7, 5.0, 20.0, 10.0).unwrap_err().contains("even"));
        assert!(bandpass(8, 20.0, 5.0, 10.0).unwrap_err().contains("low < high"));
    }
}
