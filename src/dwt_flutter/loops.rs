//! One DWT loop with ideal actuation, solved in the frequency domain: its points, the modes its aero model
//! carries, its delay and its mode-shape error → its flutter speed, the error against the truth's, and its
//! static divergence.

use super::truth::Truth;
use crate::aero::C64;
use crate::equivalence::{noise::perturbed_shapes_at, Equivalence, EquivalenceError};
use crate::placement::Candidates;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopSpec {
    /// Node ids of the j points.
    pub points: Vec<u32>,
    /// Modes m the loop's aerodynamic model carries (the first m of the truth).
    pub aero_modes: usize,
    /// Pure delay between measurement and applied force (s).
    pub delay_s: f64,
    /// Relative mode-shape error ε of Φ̂_j (0.1 = 10 %; −0.1 is the antithetic draw of the same seed).
    pub shape_noise: f64,
    pub seed: u64,
    /// The truth modes (1-based) the aero model carries, when not the first `aero_modes`.
    #[serde(default)]
    pub aero_mode_list: Option<Vec<usize>>,
}

impl LoopSpec {
    /// The loop at `points` with an aero model in `aero_modes` modes, no delay, exact shapes.
    pub fn nominal(points: Vec<u32>, aero_modes: usize) -> LoopSpec {
        LoopSpec {
            points,
            aero_modes,
            delay_s: 0.0,
            shape_noise: 0.0,
            seed: 0,
            aero_mode_list: None,
        }
    }

    /// The 0-based truth modes of the aero model.
    pub fn aero_mode_indices(&self) -> Vec<usize> {
        match &self.aero_mode_list {
            Some(l) => l.iter().map(|i| i.saturating_sub(1)).collect(),
            None => (0..self.aero_modes).collect(),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopFlutter {
    /// The loop's flutter speed (None: no neutral point found near the reference's).
    pub flutter_speed_m_s: Option<f64>,
    pub flutter_frequency_hz: Option<f64>,
    /// 100 (V_dwt / V_ref − 1).
    pub error_percent: Option<f64>,
    /// The loop's static divergence speed from K x = q∞ P Q_mm(0) T x, if any (m/s).
    pub divergence_speed_m_s: Option<f64>,
    pub cond_phi_hat: f64,
}

/// Φ_j (truth shapes at the points, j × n) of `points`.
pub fn point_shapes(c: &Candidates, points: &[u32], n: usize) -> Result<DMatrix<f64>, EquivalenceError> {
    let rows: Vec<usize> = points
        .iter()
        .enumerate()
        .map(|(i, &id)| {
            c.index_of(id).ok_or_else(|| EquivalenceError::Invalid {
                field: format!("points[{}]", i + 1),
                value: id.to_string(),
                reason: c.why_not(id).into(),
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(c.phi.select_rows(&rows).columns(0, n).into_owned())
}

/// The loop's estimator and force mapping for `spec` (shape error applied to Φ̂_j).
pub fn equivalence(truth: &Truth, c: &Candidates, spec: &LoopSpec) -> Result<Equivalence, EquivalenceError> {
    let phi_j = point_shapes(c, &spec.points, truth.n_modes())?;
    if spec.aero_modes > truth.n_modes() {
        return Err(EquivalenceError::Invalid {
            field: "loop.modes".into(),
            value: spec.aero_modes.to_string(),
            reason: format!("the truth carries only {} modes", truth.n_modes()),
        });
    }
    let idx = spec.aero_mode_indices();
    if let Some(l) = &spec.aero_mode_list {
        let bad = l.iter().find(|&&i| i == 0 || i > truth.n_modes());
        let dup = l.iter().enumerate().any(|(k, i)| l[..k].contains(i));
        if l.is_empty() || bad.is_some() || dup || l.len() != spec.aero_modes {
            return Err(EquivalenceError::Invalid {
                field: "loop.aero_mode_list".into(),
                value: format!("{l:?}"),
                reason: format!(
                    "name {} distinct modes in 1..={} (the aero model's modes)",
                    spec.aero_modes,
                    truth.n_modes()
                ),
            });
        }
    }
    let hat = phi_j.select_columns(&idx);
    // a negative ε is the antithetic draw of the same seed, Φ ∘ (1 − |ε| N)
    let hat = if spec.shape_noise != 0.0 {
        perturbed_shapes_at(&hat, &spec.points, spec.shape_noise, spec.seed)
    } else {
        hat
    };
    let mut eq = Equivalence::new(&phi_j, &hat)?;
    eq.aero_mode_indices = idx;
    Ok(eq)
}

/// Static divergence of the loop: the lowest q∞ > 0 where K − q∞ Re Q_dwt(0) is singular, as a speed;
/// None when there is none. Q_dwt(0) has rank j < n, so most eigenvalues of K⁻¹ Q_dwt(0) are zero up to
/// round-off: only those above 1e-12 of the largest count (as `flutter::crossings::divergence` does),
/// else a round-off eigenvalue of 1e-22 reads as a divergence at 5.5e10 m/s.
pub fn divergence_speed(truth: &Truth, eq: &Equivalence) -> Option<f64> {
    let q0 = truth.spline.value(0.0).map(|z| z.re);
    let qd = &eq.p * eq.q_mm(&q0) * &eq.t;
    let kinv = truth.st.k.clone().try_inverse()?;
    let mu = crate::linalg::eigenvalues(&(kinv * qd), "K⁻¹ Q_dwt(0) (loop divergence)").ok()?;
    let scale = mu.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let max_real = mu
        .iter()
        .filter(|z| z.re > 1e-12 * scale && z.im.abs() <= 1e-9 * scale.max(1e-300))
        .map(|z| z.re)
        .fold(0.0, f64::max);
    (max_real > 0.0).then(|| (2.0 / (max_real * truth.reference.density_kg_m3)).sqrt())
}

/// The loop's flutter by continuation from the reference (any delay), and its divergence.
pub fn solve(truth: &Truth, c: &Candidates, spec: &LoopSpec) -> Result<LoopFlutter, EquivalenceError> {
    let eq = equivalence(truth, c, spec)?;
    let p = truth.solver().dwt_point(truth.start, &eq, spec.delay_s);
    let v_ref = truth.start.velocity_m_s;
    Ok(LoopFlutter {
        flutter_speed_m_s: p.map(|p| p.velocity_m_s),
        flutter_frequency_hz: p.map(|p| p.frequency_hz()),
        error_percent: p.map(|p| 100.0 * (p.velocity_m_s / v_ref - 1.0)),
        divergence_speed_m_s: divergence_speed(truth, &eq),
        cond_phi_hat: eq.cond_phi_hat,
    })
}

/// The loop's Q_dwt(ik) = P Q_mm(ik) T at one k (no delay), for tests and plots.
pub fn q_dwt(truth: &Truth, eq: &Equivalence, k: f64) -> DMatrix<C64> {
    eq.p.map(C64::from) * eq.q_mm(&truth.spline.value(k)) * eq.t.map(C64::from)
}
