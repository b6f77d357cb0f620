//! The sampled loop's own eigenvalues: the time-domain loop at a constant speed is a linear map from one
//! sample's state to the next (plant, controller, band-limit filters, aero lags, delay line, held input),
//! so its transition matrix Φ is read column by column by stepping it from unit states, and its roots are
//! s = ln(λ(Φ)) / h.
//!
//! The continuous loop (`linear`) and the frequency-domain loop leave the sampling out: the sensors read at
//! t_k and the forces held over [t_k, t_k+1) act on the structure half a step late, and the acceleration
//! the estimator sees carries the force of the step before. Where a spillover mode of the structure is
//! lightly damped, that lag can turn it unstable far below the continuous onset; the roots of Φ show it
//! (and where), with no run and no envelope fit.

use super::linear::{scan_with, Abscissa, LinearLoop, Scan};
use super::time_domain::{LoopState, TimeLoop};
use nalgebra::DMatrix;

/// Where each part of a `LoopState` sits in the flat state vector (the delay line in age order, so that
/// a step moves it by a fixed permutation whatever the ring's head).
struct Layout {
    n_plant: usize,
    n_controller: usize,
    band: Vec<usize>,
    n_lags: usize,
    n_ring: usize,
    slot: usize,
    n_u: usize,
    n_latched: usize,
}

impl Layout {
    fn of(st: &LoopState) -> Layout {
        let n_u = st.u_prev.len();
        Layout {
            n_plant: st.plant.len(),
            n_controller: st.controller.len(),
            band: st.band.iter().map(|b| b.len()).collect(),
            n_lags: st.lags.len(),
            n_ring: st.ring.len(),
            slot: n_u.max(1),
            n_u,
            n_latched: st.latched.len(),
        }
    }

    fn len(&self) -> usize {
        self.n_plant
            + self.n_controller
            + self.band.iter().sum::<usize>()
            + self.n_lags
            + self.n_ring
            + self.n_u
            + self.n_latched
    }

    /// The ring's slots from the head (the next to be written) on.
    fn ring_order(&self, head: usize) -> impl Iterator<Item = usize> + '_ {
        let slots = self.n_ring / self.slot;
        (0..slots).map(move |i| (head + i) % slots.max(1))
    }

    fn flatten(&self, st: &LoopState) -> Vec<f64> {
        let mut x = Vec::with_capacity(self.len());
        x.extend_from_slice(&st.plant);
        x.extend_from_slice(&st.controller);
        st.band.iter().for_each(|b| x.extend_from_slice(b));
        x.extend_from_slice(&st.lags);
        for s in self.ring_order(st.head) {
            x.extend_from_slice(&st.ring[s * self.slot..(s + 1) * self.slot]);
        }
        x.extend_from_slice(&st.u_prev);
        x.extend_from_slice(&st.latched);
        x
    }

    /// `template` with its linear parts taken from `x` (head 0, no pending noise, past the first sample).
    fn state(&self, template: &LoopState, x: &[f64]) -> LoopState {
        let mut it = x.iter().copied();
        let mut take = |n: usize| -> Vec<f64> { it.by_ref().take(n).collect() };
        let mut st = template.clone();
        st.plant = take(self.n_plant);
        st.controller = take(self.n_controller);
        st.band = self.band.iter().map(|&n| take(n)).collect();
        st.lags = take(self.n_lags);
        st.ring = take(self.n_ring);
        st.head = 0;
        st.u_prev = take(self.n_u);
        st.latched = take(self.n_latched);
        st.sample = st.sample.max(1);
        st.pending_noise = None;
        st
    }
}

/// The transition matrix of one loop sample at flow velocity `v_m_s` (noise-free). The loop's running
/// state is put back afterwards.
pub fn transition(lp: &mut TimeLoop, v_m_s: f64) -> Result<DMatrix<f64>, String> {
    let saved = lp.save();
    let layout = Layout::of(&saved);
    let n = layout.len();
    let mut phi = DMatrix::zeros(n, n);
    let mut x = vec![0.0; n];
    for i in 0..n {
        x.iter_mut().for_each(|v| *v = 0.0);
        x[i] = 1.0;
        lp.restore(&layout.state(&saved, &x)).map_err(|e| e.to_string())?;
        lp.step(v_m_s, None);
        let next = layout.flatten(&lp.save());
        phi.column_mut(i).copy_from_slice(&next);
    }
    lp.restore(&saved).map_err(|e| e.to_string())?;
    Ok(phi)
}

/// The sampled loop's least stable root at `v_m_s`, as a continuous-time equivalent (growth rate and
/// frequency of s = ln λ / h). Roots at λ = 0 (states a step overwrites) are no motion and are skipped.
pub fn abscissa(lp: &mut TimeLoop, v_m_s: f64) -> Result<Abscissa, String> {
    let h = lp.step_s();
    let phi = transition(lp, v_m_s)?;
    let n = phi.nrows();
    // bounded and NaN-checked (crate::linalg): a diverged transition must be an error, not a hang
    let top = crate::linalg::eigenvalues(&phi, "the sampled loop's transition matrix")
        .map_err(|e| e.to_string())?
        .iter()
        .filter(|l| l.norm() > 1e-12)
        .map(|l| (l.norm().ln() / h, l.im.atan2(l.re).abs() / h))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .ok_or_else(|| "the sampled loop has no states".to_string())?;
    if !top.0.is_finite() {
        return Err(format!("the sampled loop's transition at {v_m_s} m/s is not finite"));
    }
    Ok(Abscissa {
        velocity_m_s: v_m_s,
        growth_rate_1_s: top.0,
        frequency_hz: top.1 / (2.0 * std::f64::consts::PI),
        n_states: n,
    })
}

/// Every root of the sampled loop at `v_m_s` as a continuous-time equivalent s = ln λ / h (the principal
/// logarithm: frequencies up to the Nyquist frequency), skipping λ = 0 (states a step overwrites). These
/// are the poles a record of the time loop holds, which `identify` is checked against.
pub fn poles(lp: &mut TimeLoop, v_m_s: f64) -> Result<Vec<nalgebra::Complex<f64>>, String> {
    let h = lp.step_s();
    let phi = transition(lp, v_m_s)?;
    let roots: Vec<nalgebra::Complex<f64>> = crate::linalg::eigenvalues(&phi, "the sampled loop's transition matrix")
        .map_err(|e| e.to_string())?
        .iter()
        .filter(|l| l.norm() > 1e-12)
        .map(|l| l.ln() / h)
        .collect();
    if roots.iter().any(|s| !(s.re.is_finite() && s.im.is_finite())) {
        return Err(format!("the sampled loop's transition at {v_m_s} m/s is not finite"));
    }
    Ok(roots)
}

/// The lowest velocity in [v_lo, v_hi] where the sampled loop turns unstable: `n` speeds, then bisection
/// to `rel_tol`; growth within `lin`'s round-off tolerance is neutral, as for the continuous loop.
pub fn scan(lp: &mut TimeLoop, lin: &LinearLoop, v_lo: f64, v_hi: f64, n: usize, rel_tol: f64) -> Result<Scan, String> {
    scan_with(v_lo, v_hi, n, rel_tol, |v| {
        let a = abscissa(lp, v)?;
        Ok((lin.grows(&a)?, a))
    })
}
