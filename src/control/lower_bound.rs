//! A provable lower bound on the mixed-sensitivity optimum, frequency by frequency.
//!
//! At one ω write G = G(jω) (square, invertible), a = min_i |W_P,i|², u = min_i |W_U,i|²,
//! g = min_i |W_G,i|² and σ = σ_min(G). For any controller, T = GKS and S + T = I, so with
//! KS = G⁻¹T, for every unit vector x
//!   ‖T_zw x‖² ≥ a‖Sx‖² + u‖G⁻¹Tx‖² + g‖Tx‖².
//! Pick x ∝ T⁻¹v with v the left singular vector of G for σ (if T is singular, x in its kernel
//! gives ‖T_zw x‖² ≥ a directly): then ‖G⁻¹Tx‖ = ‖Tx‖/σ, and with t = ‖Tx‖, ‖Sx‖ ≥ |1 − t|, so
//!   ‖T_zw x‖² ≥ a(1 − t)² + μt²,  μ = g + u/σ²,   whose minimum over t is aμ/(a + μ).
//! Hence ‖T_zw‖∞ ≥ max_ω √(aμ/(a + μ)) for every (even unstable) controller; a controller
//! diagonal in G's singular vectors attains it pointwise, so the bound is tight up to the
//! stability (interpolation) constraints. With equal weights on every channel the minima are
//! exact; with unequal ones the bound stays valid, only more conservative.

use super::bounded;
use super::design::ChannelSystems;
use super::hinf_norm::FrequencyEvaluator;
use super::ss::StateSpace;
use crate::linalg::EigenError;
use nalgebra::Complex;

/// The bound and the frequency (Hz) where it is largest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowerBound {
    pub value: f64,
    pub freq_hz: f64,
}

/// √(aμ/(a + μ)) at ω (rad/s); 0 where G is singular or not finite.
fn at(g: &mut FrequencyEvaluator, w: &mut [Vec<FrequencyEvaluator>; 3], omega: f64) -> Result<f64, EigenError> {
    let s = Complex::new(0.0, omega);
    let Some(gj) = g.eval(s) else { return Ok(0.0) };
    let sv = bounded::singular_values(&gj, "plant frequency response")?;
    let sigma = sv.iter().copied().fold(f64::INFINITY, f64::min);
    let mut mins = [f64::INFINITY; 3];
    for (k, ws) in w.iter_mut().enumerate() {
        for e in ws.iter_mut() {
            let m = e.eval(s).map(|h| h[(0, 0)].norm_sqr()).unwrap_or(f64::INFINITY);
            mins[k] = mins[k].min(m);
        }
    }
    let [a, u, gg] = mins;
    if sigma <= 0.0 || !sigma.is_finite() {
        return Ok(a.sqrt());
    }
    let mu = gg + u / (sigma * sigma);
    Ok((a * mu / (a + mu)).sqrt())
}

/// max over ω of the pointwise bound: a log grid from 1e-3 to 1e5 Hz (40 points per decade,
/// plus the plant's and weights' pole frequencies), each local maximum refined by golden section.
/// A grid maximum is itself a valid lower bound; refinement only tightens it.
pub fn mixed_sensitivity(g: &StateSpace, w: &ChannelSystems) -> Result<LowerBound, EigenError> {
    let mut ge = FrequencyEvaluator::new(g);
    let mut we = [
        w.w_p.iter().map(FrequencyEvaluator::new).collect::<Vec<_>>(),
        w.w_u.iter().map(FrequencyEvaluator::new).collect(),
        w.w_g.iter().map(FrequencyEvaluator::new).collect(),
    ];
    let tau = 2.0 * std::f64::consts::PI;
    let mut om: Vec<f64> = (0..=320).map(|k| tau * 1e-3 * 10f64.powf(k as f64 / 40.0)).collect();
    let mut systems = vec![g];
    systems.extend(w.w_p.iter().chain(&w.w_u).chain(&w.w_g));
    for sys in systems {
        for z in crate::linalg::eigenvalues(&sys.a, "plant or weight A")? {
            if z.im > 0.0 {
                om.push(z.im);
                om.push(z.norm());
            }
        }
    }
    om.sort_by(|a, b| a.total_cmp(b));
    om.dedup();
    let vals: Vec<f64> = om.iter().map(|&x| at(&mut ge, &mut we, x)).collect::<Result<_, _>>()?;
    let mut best = (0.0f64, 0.0f64);
    for i in 0..om.len() {
        let local = (i == 0 || vals[i] >= vals[i - 1]) && (i + 1 == om.len() || vals[i] >= vals[i + 1]);
        if vals[i] > best.0 {
            best = (vals[i], om[i]);
        }
        if !local || vals[i] < 0.5 * vals.iter().copied().fold(0.0, f64::max) {
            continue;
        }
        let (mut a, mut b) = (om[i.saturating_sub(1)].ln(), om[(i + 1).min(om.len() - 1)].ln());
        let r = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..40 {
            let (x1, x2) = (b - r * (b - a), a + r * (b - a));
            let (f1, f2) = (at(&mut ge, &mut we, x1.exp())?, at(&mut ge, &mut we, x2.exp())?);
            for (f, x) in [(f1, x1), (f2, x2)] {
                if f > best.0 {
                    best = (f, x.exp());
                }
            }
            if f1 > f2 {
                b = x2;
            } else {
                a = x1;
            }
        }
    }
    Ok(LowerBound {
        value: best.0,
        freq_hz: best.1 / tau,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn scalar_static_problem_has_the_closed_form_bound_and_a_controller_attains_it() {
        // G = 2 (static), W_P = 1, W_U = 0.5, W_G = 0.3: μ = 0.09 + 0.25/4, bound √(μ/(1 + μ)).
        let g = StateSpace::gain(DMatrix::from_element(1, 1, 2.0));
        let c = |v: f64| StateSpace::gain(DMatrix::from_element(1, 1, v));
        let w = ChannelSystems {
            w_p: vec![c(1.0)],
            w_u: vec![c(0.5)],
            w_g: vec![c(0.3)],
        };
        let mu: f64 = 0.09 + 0.25 / 4.0;
        let want = (mu / (1.0 + mu)).sqrt();
        let b = mixed_sensitivity(&g, &w).unwrap();
        assert!((b.value - want).abs() < 1e-14, "{} vs {want}", b.value);
        // The static controller with T = 1/(1 + μ) meets it: |T_zw|² = (1 − T)² + μ T².
        let t = 1.0 / (1.0 + mu);
        assert!((((1.0 - t).powi(2) + mu * t * t).sqrt() - want).abs() < 1e-14);
    }
}
