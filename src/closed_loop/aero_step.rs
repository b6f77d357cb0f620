//! The loop's aerodynamic path at one sample, shared by the time-domain loop and the DwtAero FMU:
//!
//!   [U; U̇; Ü] (3j) → estimator q̂ = Φ̂_j⁺ U (eq 27) → minimum-state aero at V (eq 21 in the time domain,
//!   the lag states x_a held) → f̄ (m) → force mapping f_ref = P f̄ (eq 28, j)
//!
//! and the lags over a step of length h, exact for the held E q̂̇ (decay e^{−λ V h / b}).

use super::aero::LoopAero;
use crate::equivalence::Equivalence;
use nalgebra::DMatrix;

/// Row-major copy of a matrix (the inner loops below walk rows).
pub(crate) fn rows(m: &DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

#[derive(Debug, Clone)]
pub struct AeroStep {
    j: usize,
    m: usize,
    nl: usize,
    est: Vec<f64>,
    fmap: Vec<f64>,
    a0: Vec<f64>,
    a1: Vec<f64>,
    a2: Vec<f64>,
    d_rfa: Vec<f64>,
    e_rfa: Vec<f64>,
    lags: Vec<f64>,
    b_ref_m: f64,
    pub density_kg_m3: f64,
    /// Lag states x_a (nl).
    pub xa: Vec<f64>,
    /// q̂, q̂̇, q̂̈ of the last `forces` (m each).
    pub qh: Vec<f64>,
    pub qhd: Vec<f64>,
    pub qhdd: Vec<f64>,
    fbar: Vec<f64>,
    /// Force references of the last `forces` (j).
    pub fref: Vec<f64>,
    // decay of each lag over (lag_v, lag_h)
    lag_v: f64,
    lag_h: f64,
    lag_phi: Vec<f64>,
    lag_gain: Vec<f64>,
}

impl AeroStep {
    pub fn new(aero: &LoopAero, eq: &Equivalence, density_kg_m3: f64) -> AeroStep {
        let am = aero.matrices();
        let (j, m, nl) = (eq.n_points, eq.n_aero_modes, am.lags.len());
        AeroStep {
            j,
            m,
            nl,
            est: rows(&eq.estimator),
            fmap: rows(&eq.force_map),
            a0: rows(&am.a0),
            a1: rows(&am.a1),
            a2: rows(&am.a2),
            d_rfa: rows(&am.d),
            e_rfa: rows(&am.e),
            lags: am.lags,
            b_ref_m: aero.b_ref_m,
            density_kg_m3,
            xa: vec![0.0; nl],
            qh: vec![0.0; m],
            qhd: vec![0.0; m],
            qhdd: vec![0.0; m],
            fbar: vec![0.0; m],
            fref: vec![0.0; j],
            lag_v: f64::NAN,
            lag_h: f64::NAN,
            lag_phi: vec![0.0; nl],
            lag_gain: vec![0.0; nl],
        }
    }

    pub fn n_points(&self) -> usize {
        self.j
    }

    pub fn n_modes(&self) -> usize {
        self.m
    }

    pub fn n_lags(&self) -> usize {
        self.nl
    }

    /// Multiply-adds of one `forces` and one `advance`.
    pub fn macs(&self) -> usize {
        let (j, m, nl) = (self.j, self.m, self.nl);
        3 * m * j + 3 * m * m + m * nl + nl * m + j * m
    }

    /// f_ref at flow velocity `v` from the sensors `y` = [U; U̇; Ü] and the lag states now.
    pub fn forces(&mut self, y: &[f64], v: f64) {
        let (j, m, nl) = (self.j, self.m, self.nl);
        let q_dyn = 0.5 * self.density_kg_m3 * v * v;
        let tb = self.b_ref_m / v;
        // estimator (eq 27)
        let (u, ud, udd) = (&y[..j], &y[j..2 * j], &y[2 * j..3 * j]);
        for r in 0..m {
            let row = &self.est[r * j..(r + 1) * j];
            let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
            for (p, e) in row.iter().enumerate() {
                a += e * u[p];
                b += e * ud[p];
                c += e * udd[p];
            }
            self.qh[r] = a;
            self.qhd[r] = b;
            self.qhdd[r] = c;
        }
        // aero forces from the lag states
        for (r, fb_r) in self.fbar.iter_mut().enumerate() {
            let (r0, r1, r2) = (
                &self.a0[r * m..(r + 1) * m],
                &self.a1[r * m..(r + 1) * m],
                &self.a2[r * m..(r + 1) * m],
            );
            let mut s = 0.0;
            for c in 0..m {
                s += r0[c] * self.qh[c] + tb * (r1[c] * self.qhd[c] + tb * r2[c] * self.qhdd[c]);
            }
            for (dl, x) in self.d_rfa[r * nl..(r + 1) * nl].iter().zip(&self.xa) {
                s += dl * x;
            }
            *fb_r = q_dyn * s;
        }
        // force mapping (eq 28)
        for (p, f) in self.fref.iter_mut().enumerate() {
            *f = self.fmap[p * m..(p + 1) * m]
                .iter()
                .zip(&self.fbar)
                .map(|(a, b)| a * b)
                .sum();
        }
    }

    /// The lags over a step of `h` at `v`, driven by the q̂̇ of the last `forces`.
    pub fn advance(&mut self, v: f64, h: f64) {
        let (m, nl) = (self.m, self.nl);
        if v != self.lag_v || h != self.lag_h {
            self.lag_v = v;
            self.lag_h = h;
            let tb = self.b_ref_m / v;
            for l in 0..nl {
                let rate = self.lags[l] / tb;
                let phi = (-rate * h).exp();
                self.lag_phi[l] = phi;
                self.lag_gain[l] = (1.0 - phi) / rate;
            }
        }
        for l in 0..nl {
            let ex: f64 = self.e_rfa[l * m..(l + 1) * m]
                .iter()
                .zip(&self.qhd)
                .map(|(a, b)| a * b)
                .sum();
            self.xa[l] = self.lag_phi[l] * self.xa[l] + self.lag_gain[l] * ex;
        }
    }

    /// Zero lags (the start of a run).
    pub fn reset(&mut self) {
        self.xa.iter_mut().for_each(|x| *x = 0.0);
        self.lag_v = f64::NAN;
    }

    /// Which of the 3j sensor inputs reach f_ref directly (a column of P A_i Φ̂⁺ that is not zero).
    pub fn feeds_through(&self) -> Vec<bool> {
        let (j, m) = (self.j, self.m);
        let mut out = vec![false; 3 * j];
        for (kind, a) in [&self.a0, &self.a1, &self.a2].into_iter().enumerate() {
            for p in 0..j {
                // column p of A est, then any row of fmap times it
                let col: Vec<f64> = (0..m)
                    .map(|r| (0..m).map(|c| a[r * m + c] * self.est[c * j + p]).sum())
                    .collect();
                out[kind * j + p] = (0..j).any(|i| (0..m).map(|r| self.fmap[i * m + r] * col[r]).sum::<f64>() != 0.0);
            }
        }
        out
    }
}
