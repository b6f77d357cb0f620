//! The weighted norm of the loop as it runs: the rig sampled exactly (ZOH) at the controller's
//! step, closed by the discrete controller, with the continuous weights at the true frequency,
//!   max over 0 < ω < π/T of σ̄([W_P(jω) S_d; W_U(jω) K_d S_d; W_G(jω) T_d]),  z = e^{jωT},
//! S_d = (I + G_d K_d)⁻¹, T_d = G_d K_d S_d. It is what the continuous design's norm should be
//! close to; a near-optimal continuous controller with fast modes can be far from it.

use super::design::ChannelSystems;
use super::discretise::DiscreteController;
use super::hinf_norm::{max_singular_value, FrequencyEvaluator, NormResult};
use super::ss::StateSpace;
use nalgebra::{Complex, DMatrix};

struct Loop {
    g: FrequencyEvaluator,
    k: FrequencyEvaluator,
    w: [Vec<FrequencyEvaluator>; 3],
    step_s: f64,
    p: usize,
    latency: i32,
}

impl Loop {
    /// σ̄ of the weighted sampled loop at ω (rad/s); +∞ where singular, NaN if not finite.
    fn sigma(&mut self, omega: f64) -> f64 {
        let z = Complex::from_polar(1.0, omega * self.step_s);
        let s = Complex::new(0.0, omega);
        let (Some(g), Some(k)) = (self.g.eval(z), self.k.eval(z)) else {
            return f64::INFINITY;
        };
        // the voltage reaches the rig `latency` samples late: G_d z^−L (|z^−L| = 1, so K S keeps its norm)
        let g = g * z.powi(-self.latency);
        let p = self.p;
        let Some(sens) = (DMatrix::identity(p, p) + &g * &k).try_inverse() else {
            return f64::INFINITY;
        };
        let ks = &k * &sens;
        let t = &g * &ks;
        let m = ks.nrows();
        let mut out = DMatrix::zeros(2 * p + m, p);
        for (block, (mat, row0)) in [(&sens, 0), (&ks, p), (&t, p + m)].into_iter().enumerate() {
            for i in 0..mat.nrows() {
                let wi = self.w[block][i]
                    .eval(s)
                    .map(|h| h[(0, 0)])
                    .unwrap_or(Complex::new(f64::INFINITY, 0.0));
                for j in 0..p {
                    out[(row0 + i, j)] = wi * mat[(i, j)];
                }
            }
        }
        max_singular_value(&out)
    }
}

/// The sampled loop's weighted norm and where it peaks (rad/s), with the controller's voltage reaching
/// the rig `latency` samples after it is computed. The loop must be stable (check its spectral radius
/// first): the sweep measures, it does not prove stability.
pub fn weighted_norm(
    g: &StateSpace,
    w: &ChannelSystems,
    k: &DiscreteController,
    latency: usize,
) -> Result<NormResult, String> {
    let gd = crate::rig::discrete::zoh(&g.a, &g.b, &g.c, k.step_s).map_err(|e| e.to_string())?;
    let gd = StateSpace {
        a: gd.ad,
        b: gd.bd,
        c: gd.c,
        d: g.d.clone(),
    };
    let mut lp = Loop {
        g: FrequencyEvaluator::new(&gd),
        k: FrequencyEvaluator::new(&k.ss),
        w: [
            w.w_p.iter().map(FrequencyEvaluator::new).collect(),
            w.w_u.iter().map(FrequencyEvaluator::new).collect(),
            w.w_g.iter().map(FrequencyEvaluator::new).collect(),
        ],
        step_s: k.step_s,
        p: g.n_outputs(),
        latency: latency as i32,
    };
    let nyq = std::f64::consts::PI / k.step_s;
    // Log grid, 60 points per decade from 1e-3 Hz to Nyquist, plus the angle of every discrete
    // pole of plant and controller (where lightly damped peaks sit).
    let lo = 2.0 * std::f64::consts::PI * 1e-3;
    let decades = (nyq / lo).log10();
    let npts = (decades * 60.0).ceil() as usize;
    let mut om: Vec<f64> = (0..=npts)
        .map(|i| lo * 10f64.powf(decades * i as f64 / npts as f64))
        .collect();
    for a in [&gd.a, &k.ss.a] {
        for z in crate::linalg::eigenvalues(a, "sampled-loop plant or controller A").map_err(|e| e.to_string())? {
            let ang = z.arg().abs() / k.step_s;
            if ang > lo && ang < nyq {
                om.push(ang);
            }
        }
    }
    om.sort_by(|a, b| a.total_cmp(b));
    om.dedup();
    let vals: Vec<f64> = om.iter().map(|&x| lp.sigma(x)).collect();
    if let Some(i) = vals.iter().position(|v| v.is_nan()) {
        return Err(format!(
            "the sampled loop's response is not finite at {:.4e} Hz",
            om[i] / (2.0 * std::f64::consts::PI)
        ));
    }
    let mut idx: Vec<usize> = (0..om.len())
        .filter(|&i| (i == 0 || vals[i] >= vals[i - 1]) && (i + 1 == om.len() || vals[i] >= vals[i + 1]))
        .collect();
    idx.sort_by(|&a, &b| vals[b].total_cmp(&vals[a]));
    idx.truncate(8);
    let mut best = NormResult {
        norm: 0.0,
        omega_rad_s: 0.0,
    };
    for &i in &idx {
        if vals[i] > best.norm {
            best = NormResult {
                norm: vals[i],
                omega_rad_s: om[i],
            };
        }
        let (mut a, mut b) = (om[i.saturating_sub(1)].ln(), om[(i + 1).min(om.len() - 1)].ln());
        let r = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..40 {
            let (x1, x2) = (b - r * (b - a), a + r * (b - a));
            let (f1, f2) = (lp.sigma(x1.exp()), lp.sigma(x2.exp()));
            for (f, x) in [(f1, x1), (f2, x2)] {
                if f > best.norm {
                    best = NormResult {
                        norm: f,
                        omega_rad_s: x.exp(),
                    };
                }
            }
            if f1 > f2 {
                b = x2;
            } else {
                a = x1;
            }
        }
    }
    Ok(best)
}
