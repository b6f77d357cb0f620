//! Frequency responses of the force loop u = K e, e = f_ref − f, f = G u: S = (I + GK)⁻¹,
//! KS and T = GKS per frequency, and their largest singular values (what the weights bound).

use super::hinf_norm::{max_singular_value, FrequencyEvaluator};
use super::ss::StateSpace;
use nalgebra::{Complex, DMatrix};

pub struct LoopResponse {
    pub freq_hz: f64,
    pub s: DMatrix<Complex<f64>>,
    pub ks: DMatrix<Complex<f64>>,
    pub t: DMatrix<Complex<f64>>,
}

impl LoopResponse {
    pub fn sigma(&self) -> (f64, f64, f64) {
        (
            max_singular_value(&self.s),
            max_singular_value(&self.ks),
            max_singular_value(&self.t),
        )
    }
}

/// S, KS, T of the continuous loop at each frequency (None where singular).
pub fn responses(g: &StateSpace, k: &StateSpace, freqs_hz: &[f64]) -> Vec<Option<LoopResponse>> {
    let mut ge = FrequencyEvaluator::new(g);
    let mut ke = FrequencyEvaluator::new(k);
    let p = g.n_outputs();
    freqs_hz
        .iter()
        .map(|&f| {
            let s_ = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
            let gj = ge.eval(s_)?;
            let kj = ke.eval(s_)?;
            let s = (DMatrix::identity(p, p) + &gj * &kj).try_inverse()?;
            let ks = &kj * &s;
            let t = &gj * &ks;
            Some(LoopResponse { freq_hz: f, s, ks, t })
        })
        .collect()
}
