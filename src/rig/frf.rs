//! Frequency responses of the rig: continuous H(iω) = C (iωI − A)⁻¹ B and the ZOH-sampled
//! H_d(e^{iωh}) = C (e^{iωh} I − A_d)⁻¹ B_d (what a sampled simulation reproduces exactly).

use nalgebra::{Complex, DMatrix};

fn to_complex(m: &DMatrix<f64>) -> DMatrix<Complex<f64>> {
    m.map(|v| Complex::new(v, 0.0))
}

/// H(s) = C (sI − A)⁻¹ B at one complex s; None if sI − A is singular there.
pub fn transfer_at(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    s: Complex<f64>,
) -> Option<DMatrix<Complex<f64>>> {
    let n = a.nrows();
    let mut m = -to_complex(a);
    for i in 0..n {
        m[(i, i)] += s;
    }
    let x = m.lu().solve(&to_complex(b))?;
    Some(to_complex(c) * x)
}

/// Continuous response at frequency `freq_hz`.
pub fn continuous_frf(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    freq_hz: f64,
) -> Option<DMatrix<Complex<f64>>> {
    transfer_at(a, b, c, Complex::new(0.0, 2.0 * std::f64::consts::PI * freq_hz))
}

/// Sampled response of the ZOH model at `freq_hz`.
pub fn discrete_frf(
    ad: &DMatrix<f64>,
    bd: &DMatrix<f64>,
    c: &DMatrix<f64>,
    step_s: f64,
    freq_hz: f64,
) -> Option<DMatrix<Complex<f64>>> {
    let z = Complex::from_polar(1.0, 2.0 * std::f64::consts::PI * freq_hz * step_s);
    transfer_at(ad, bd, c, z)
}
