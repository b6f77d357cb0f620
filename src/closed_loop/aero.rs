//! The loop's aerodynamic model: a minimum-state RFA of the m × m block Q_mm of the truth's GAFs (the
//! modes the loop estimates and forces), with the flow velocity a run-time input.
//!
//! Time domain (DESIGN.md §2, paper eq 21), driven by the estimates of eq 27:
//!   ẋ_a = −(V/b) diag(γ) x_a + E q̂̇,   f̄ = q∞ [A0 q̂ + (b/V) A1 q̂̇ + (b/V)² A2 q̂̈ + D x_a],
//! and the point forces of eq 28, f_ref = (Φ̂_jᵀ)⁺ f̄. Only scalars depend on V, so a run can ramp it.
//! The lags γ > 0 make the aero block stable at every V; the fit covers the k list of the truth, which
//! `dwt_flutter::truth` extends to the loop's bandwidth at the lowest speed (`loop_k_list`).

use crate::aero::gaf::{from_real_rows, GafSet};
use crate::aero::rfa::{minimum_state, GafTable, MinimumStateFit, RfaSettings};
use crate::aero::AeroError;
use crate::equivalence::Equivalence;
use crate::lti::StateSpace;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// The fitted matrices of the loop's aero model, as plain data (what an FMU's resources hold).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopAero {
    /// Modes m the model carries.
    pub n_modes: usize,
    /// Which truth modes (0-based).
    pub mode_indices: Vec<usize>,
    pub mach: f64,
    pub b_ref_m: f64,
    /// Largest reduced frequency of the fit.
    pub k_max: f64,
    pub fit: MinimumStateFit,
}

/// The same as dense matrices, for building blocks and stepping.
#[derive(Debug, Clone)]
pub struct AeroMatrices {
    pub a0: DMatrix<f64>,
    pub a1: DMatrix<f64>,
    pub a2: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub e: DMatrix<f64>,
    pub lags: Vec<f64>,
}

impl LoopAero {
    /// Minimum-state fit of Q_mm (the first `m` modes of `gaf`) at `mach` over every k of `gaf`; k up to
    /// `k_full_weight` count fully, those above with weight (k_full_weight / k)^TAIL_EXPONENT (the tail beyond the flutter
    /// region only has to keep the high-frequency loop stable, not accurate to the last per cent).
    pub fn fit(
        gaf: &GafSet,
        mach: f64,
        modes: &[usize],
        settings: &RfaSettings,
        k_full_weight: f64,
    ) -> Result<LoopAero, AeroError> {
        let m = modes.len();
        settings.validate()?;
        let mi = gaf
            .mach
            .iter()
            .position(|x| (x - mach).abs() < 1e-12)
            .ok_or_else(|| crate::aero::error::invalid("mach", mach, "not in the GAF set's Mach list"))?;
        if m == 0 || modes.iter().any(|&i| i >= gaf.n_modes) {
            return Err(crate::aero::error::invalid(
                "loop.modes",
                format!("{modes:?}"),
                format!("the GAF set carries {} modes", gaf.n_modes),
            ));
        }
        let table = GafTable {
            k: gaf.k.clone(),
            q: (0..gaf.k.len())
                .map(|i| {
                    let q = gaf.q_matrix(mi, i);
                    DMatrix::from_fn(m, m, |r, c| q[(modes[r], modes[c])])
                })
                .collect(),
            k_weights: Some(
                gaf.k
                    .iter()
                    .map(|&k| {
                        if k <= k_full_weight {
                            1.0
                        } else {
                            (k_full_weight / k).powf(TAIL_EXPONENT)
                        }
                    })
                    .collect(),
            ),
        };
        table.check(2 + settings.n_lags)?;
        let lags = minimum_state::choose_lags(&table, settings)?;
        let fit = MinimumStateFit::fit(&table, &lags, settings)?;
        Ok(LoopAero {
            n_modes: m,
            mode_indices: modes.to_vec(),
            mach,
            b_ref_m: gaf.b_ref_m,
            k_max: gaf.k.iter().cloned().fold(0.0, f64::max),
            fit,
        })
    }

    pub fn matrices(&self) -> AeroMatrices {
        AeroMatrices {
            a0: from_real_rows(&self.fit.a0),
            a1: from_real_rows(&self.fit.a1),
            a2: from_real_rows(&self.fit.a2),
            d: from_real_rows(&self.fit.d),
            e: from_real_rows(&self.fit.e),
            lags: self.fit.lags.clone(),
        }
    }

    /// Worst element error of the fit over its k list (relative to the element's largest |Q|).
    pub fn worst_error(&self) -> f64 {
        self.fit
            .report
            .max_rel_error
            .iter()
            .flatten()
            .cloned()
            .fold(0.0, f64::max)
    }

    /// The DwtAero block at (V, ρ) through the loop's estimator and force mapping: inputs the point
    /// displacements, velocities and accelerations [U; U̇; Ü] (3j), outputs the force references f_ref (j),
    /// states the lags x_a. Feeds through (A0, A1, A2 act on the measured motion directly).
    pub fn block(&self, eq: &Equivalence, velocity_m_s: f64, density_kg_m3: f64) -> StateSpace {
        let a = self.matrices();
        let j = eq.n_points;
        let nl = a.lags.len();
        let q = 0.5 * density_kg_m3 * velocity_m_s * velocity_m_s;
        let tb = self.b_ref_m / velocity_m_s;
        let est = &eq.estimator; // m × j
        let fm = &eq.force_map; // j × m
        let mut b = DMatrix::zeros(nl, 3 * j);
        b.view_mut((0, j), (nl, j)).copy_from(&(&a.e * est));
        let mut d = DMatrix::zeros(j, 3 * j);
        d.view_mut((0, 0), (j, j)).copy_from(&(fm * &a.a0 * est * q));
        d.view_mut((0, j), (j, j)).copy_from(&(fm * &a.a1 * est * (q * tb)));
        d.view_mut((0, 2 * j), (j, j))
            .copy_from(&(fm * &a.a2 * est * (q * tb * tb)));
        StateSpace {
            a: DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(nl, a.lags.iter().map(|g| -g / tb))),
            b,
            c: fm * &a.d * q,
            d,
        }
    }
}

/// Exponent of the tail weight (k_full / k)^p. Q grows like k² in the tail (apparent mass), so p = 2 only
/// evens the tail out; p = 4 leaves it enough weight to keep the spilled high modes stable while the fit
/// holds the flutter region: on the paper plate (6 lags, k to 5.5) the loop's eigenvalue flutter speed is
/// then within 0.1 % of the exact frequency-domain one for 2-5 points (tests/dwt_linear_loop.rs); with
/// p = 0-2 it was several times worse while this was tuned.
pub const TAIL_EXPONENT: f64 = 4.0;
