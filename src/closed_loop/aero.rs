//! The loop's aerodynamic model: a minimum-state RFA of the m × m block Q_mm of the truth's GAFs (the
//! modes the loop estimates and forces), with the flow velocity a run-time input.
//!
//! Time domain (docs/physics.md, paper eq 21), driven by the estimates of eq 27:
//!   ẋ_a = −(V/b) diag(γ) x_a + E q̂̇,   f̄ = q∞ [A0 q̂ + (b/V) A1 q̂̇ + (b/V)² A2 q̂̈ + D x_a],
//! and the point forces of eq 28, f_ref = (Φ̂_jᵀ)⁺ f̄. Only scalars depend on V, so a run can ramp it.
//! The lags γ > 0 make the aero block stable at every V; the fit covers the k list of the truth, which
//! `dwt_flutter::truth` extends to the loop's bandwidth at the lowest speed (`loop_k_list`).
//!
//! No one fit suits every structure: a DLM mesh that is coarse for the high modes at low speed gives Q(ik)
//! that stops growing like k² in the tail, and a fit tuned to the flutter region then extrapolates the
//! apparent-mass term there and destabilises the spilled high modes. `LoopAero::fit_checked` therefore
//! walks a ladder (fewer lags, then a heavier tail weight, then Roger's form) and keeps the first fit that
//! is accurate between the tabulated k (hold-out) and passes the caller's check (the loop stable at the
//! lowest speed), or says what it tried.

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
    /// How the fit was chosen ("minimum-state, 6 lags, tail weight (k_case/k)^4", ...); empty for a plain
    /// `fit`.
    #[serde(default)]
    pub choice: String,
    /// Worst element error between the tabulated k (at the geometric midpoints, against the cubic spline
    /// of the table), weighted like the fit; None when not measured.
    #[serde(default)]
    pub holdout_error: Option<f64>,
}

/// One rung of the ladder `fit_checked` walks, with what became of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitAttempt {
    pub form: String,
    pub n_lags: usize,
    pub tail_exponent: f64,
    pub fit_error: f64,
    pub holdout_error: f64,
    /// Why it was not used (None: the one kept).
    pub rejected: Option<String>,
}

/// Worst hold-out error a loop aero fit may have (5 % of an element's largest weighted |Q|): on the corpus
/// a fit with 3 % left the eigenvalue flutter speed within 1 % of the exact one, one with 7 % 1.7 % off.
pub const HOLDOUT_LIMIT: f64 = 0.05;

/// Iterations of the alternating least squares per rung (a rung that needs more is judged by its errors).
const RUNG_ITERATIONS: usize = 5000;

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
        let mi = Self::mach_index(gaf, mach, modes, settings)?;
        let table = Self::table(gaf, mi, modes, k_full_weight, TAIL_EXPONENT);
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
            choice: String::new(),
            holdout_error: None,
        })
    }

    /// Where `mach` sits in the GAF set, after checking the settings and that `modes` are modes of the set.
    fn mach_index(gaf: &GafSet, mach: f64, modes: &[usize], settings: &RfaSettings) -> Result<usize, AeroError> {
        settings.validate()?;
        let mi = gaf
            .mach
            .iter()
            .position(|x| (x - mach).abs() < 1e-12)
            .ok_or_else(|| crate::aero::error::invalid("mach", mach, "not in the GAF set's Mach list"))?;
        if modes.is_empty() || modes.iter().any(|&i| i >= gaf.n_modes) {
            return Err(crate::aero::error::invalid(
                "loop.modes",
                format!("{modes:?}"),
                format!("the GAF set carries {} modes", gaf.n_modes),
            ));
        }
        Ok(mi)
    }

    /// Q_mm of `gaf` at Mach index `mi` with the tail weight (k_full_weight / k)^exponent above k_full_weight.
    fn table(gaf: &GafSet, mi: usize, modes: &[usize], k_full_weight: f64, exponent: f64) -> GafTable {
        let m = modes.len();
        GafTable {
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
                            (k_full_weight / k).powf(exponent)
                        }
                    })
                    .collect(),
            ),
        }
    }

    /// The loop's aero model by a ladder of fits: minimum-state with `settings.n_lags` lags down to 2 under
    /// the tail weight exponent 4, the same under exponent 2, then Roger's form (one lag matrix per lag, as a
    /// minimum-state model with m states per lag) with 4 down to 2 lags. A rung is kept when its worst
    /// hold-out error (between the tabulated k) is at most `HOLDOUT_LIMIT` and `check` accepts it; `check`
    /// is where the caller tests the loop it will build (stable at the lowest speed). Every rung tried is
    /// returned. When no rung passes, the error names the stage and the keys to change.
    pub fn fit_checked(
        gaf: &GafSet,
        mach: f64,
        modes: &[usize],
        settings: &RfaSettings,
        k_full_weight: f64,
        check: &dyn Fn(&LoopAero) -> Result<(), String>,
    ) -> Result<(LoopAero, Vec<FitAttempt>), AeroError> {
        let m = modes.len();
        let mi = Self::mach_index(gaf, mach, modes, settings)?;
        let k_max = gaf.k.iter().cloned().fold(0.0, f64::max);
        let q_mm = Self::table(gaf, mi, modes, k_full_weight, TAIL_EXPONENT).q;
        let spline = crate::flutter::gaf_spline::GafSpline::new(&gaf.k, &q_mm)
            .map_err(|e| crate::aero::error::invalid("reduced_frequencies", format!("{:?}", gaf.k), e.to_string()))?;
        let mut rungs: Vec<(&'static str, usize, f64)> = Vec::new();
        for exponent in [TAIL_EXPONENT, 2.0] {
            for n in (2..=settings.n_lags.max(2)).rev() {
                rungs.push(("minimum-state", n, exponent));
            }
        }
        for n in (2..=settings.n_lags.clamp(2, 4)).rev() {
            rungs.push(("roger", n, TAIL_EXPONENT));
        }
        let mut attempts = Vec::new();
        for (rung, (form, n, exponent)) in rungs.into_iter().enumerate() {
            let table = Self::table(gaf, mi, modes, k_full_weight, exponent);
            let mut rs = settings.clone();
            rs.n_lags = n;
            rs.lags = None;
            // the case's own choice gets every iteration it allows; the fallbacks are judged sooner
            rs.max_iterations = if rung == 0 {
                settings.max_iterations
            } else {
                settings.max_iterations.min(RUNG_ITERATIONS)
            };
            let fitted = table.check(2 + n).and_then(|_| {
                if form == "roger" {
                    let lags = crate::aero::rfa::roger::choose_lags(&table, &rs)?;
                    Ok(roger_as_minimum_state(
                        &crate::aero::rfa::RogerFit::fit(&table, &lags, &rs)?,
                        &table,
                        &rs,
                    ))
                } else {
                    let lags = minimum_state::choose_lags(&table, &rs)?;
                    MinimumStateFit::fit_lenient(&table, &lags, &rs)
                }
            });
            let fit = match fitted {
                Ok(f) => f,
                Err(e) => {
                    attempts.push(FitAttempt {
                        form: form.into(),
                        n_lags: n,
                        tail_exponent: exponent,
                        fit_error: f64::NAN,
                        holdout_error: f64::NAN,
                        rejected: Some(e.to_string()),
                    });
                    continue;
                }
            };
            let holdout = holdout_error(&fit, &table, &spline);
            let aero = LoopAero {
                n_modes: m,
                mode_indices: modes.to_vec(),
                mach,
                b_ref_m: gaf.b_ref_m,
                k_max,
                choice: format!("{form}, {n} lags, tail weight (k_case/k)^{exponent}"),
                holdout_error: Some(holdout),
                fit,
            };
            let rejected = if holdout.is_nan() || holdout > HOLDOUT_LIMIT {
                Some(format!(
                    "hold-out error {:.1} % > {:.0} %",
                    100.0 * holdout,
                    100.0 * HOLDOUT_LIMIT
                ))
            } else {
                check(&aero).err()
            };
            attempts.push(FitAttempt {
                form: form.into(),
                n_lags: n,
                tail_exponent: exponent,
                fit_error: aero.worst_error(),
                holdout_error: holdout,
                rejected: rejected.clone(),
            });
            if rejected.is_none() {
                return Ok((aero, attempts));
            }
        }
        let tried: Vec<String> = attempts
            .iter()
            .map(|a| {
                format!(
                    "{} {} lags: {}",
                    a.form,
                    a.n_lags,
                    a.rejected.as_deref().unwrap_or("kept")
                )
            })
            .collect();
        Err(crate::aero::error::invalid(
            "loop.aero_lags",
            settings.n_lags,
            format!(
                "loop aero model (RFA of Q_mm over k <= {k_max:.3}): no fit passed ({}); try loop.aero_lags = {}, \
                 a higher first speed in flutter.velocity_range_m_s (the k the high modes reach falls with it), \
                 or more chordwise boxes (aero.surfaces n_chord) so the DLM holds at high k",
                tried.join("; "),
                (settings.n_lags + 2).min(20)
            ),
        ))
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
/// then within 0.1 % of the exact frequency-domain one for 2-5 points (tests/it/dwt_linear_loop.rs); with
/// p = 0-2 it was several times worse while this was tuned.
pub const TAIL_EXPONENT: f64 = 4.0;

/// Worst element error of `fit` at the geometric midpoints of the nonzero k (points it was not fitted
/// on), against the cubic spline of the table, weighted and scaled like the fit report (k weights
/// interpolated, element scale max_k w_k |Q_ij| over the table, significant elements only).
pub fn holdout_error(fit: &MinimumStateFit, table: &GafTable, spline: &crate::flutter::gaf_spline::GafSpline) -> f64 {
    let scale = table.element_scale();
    let sig = &fit.report.significant;
    let wk = table.k_weights.clone().unwrap_or_else(|| vec![1.0; table.k.len()]);
    let mut worst: f64 = 0.0;
    for i in 1..table.k.len().saturating_sub(1) {
        let k = (table.k[i] * table.k[i + 1]).sqrt();
        let w = (wk[i] * wk[i + 1]).sqrt();
        let (q, f) = (spline.value(k), fit.eval(k));
        for r in 0..q.nrows() {
            for c in 0..q.ncols() {
                if sig[r][c] {
                    let e = w * (f[(r, c)] - q[(r, c)]).norm() / scale[(r, c)].max(f64::MIN_POSITIVE);
                    worst = if e.is_nan() { f64::NAN } else { worst.max(e) };
                }
            }
        }
    }
    worst
}

/// Roger's fit as a minimum-state model: D = [A_3 … A_{n+2}] (m × m n), E = [I; …; I], every lag root
/// repeated for the m states of its matrix (exactly the same Q̃(p)).
fn roger_as_minimum_state(r: &crate::aero::rfa::RogerFit, table: &GafTable, settings: &RfaSettings) -> MinimumStateFit {
    let m = table.n();
    let nl = r.lags.len();
    let mut d = DMatrix::zeros(m, m * nl);
    let mut e = DMatrix::zeros(m * nl, m);
    let mut lags = Vec::with_capacity(m * nl);
    for (l, a) in r.a_lag.iter().enumerate() {
        d.view_mut((0, l * m), (m, m)).copy_from(&from_real_rows(a));
        e.view_mut((l * m, 0), (m, m)).fill_with_identity();
        lags.extend(std::iter::repeat_n(r.lags[l], m));
    }
    let report = crate::aero::rfa::report("roger", &r.lags, table, settings.significance, 0, |k| r.eval(k));
    MinimumStateFit {
        lags,
        a0: r.a0.clone(),
        a1: r.a1.clone(),
        a2: r.a2.clone(),
        d: crate::aero::gaf::real_rows(&d),
        e: crate::aero::gaf::real_rows(&e),
        report,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::rfa::RogerFit;
    use crate::aero::C64;

    /// Q(ik) of a known 2 × 2 Roger model (two lags), tabulated: Roger's fit with the same lags recovers it,
    /// and its minimum-state form (m states per lag) must give the same Q̃ at any k, on and off the table.
    #[test]
    fn roger_as_minimum_state_is_the_same_model() {
        let lags = [0.3, 1.1];
        let a = |s: f64| DMatrix::from_row_slice(2, 2, &[1.0 * s, -0.4 * s, 0.25 * s, 0.8 * s]);
        let q = |k: f64| {
            let p = C64::new(0.0, k);
            let c = |m: DMatrix<f64>| m.map(|v| C64::new(v, 0.0));
            c(a(-0.5))
                + c(a(0.7)) * p
                + c(a(0.2)) * (p * p)
                + c(a(1.3)) * (p / (p + lags[0]))
                + c(a(-0.6)) * (p / (p + lags[1]))
        };
        let k: Vec<f64> = vec![0.0, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0, 1.5, 2.0];
        let table = GafTable {
            q: k.iter().map(|&k| q(k)).collect(),
            k,
            k_weights: None,
        };
        let settings = RfaSettings::default();
        let roger = RogerFit::fit(&table, &lags, &settings).unwrap();
        let ms = roger_as_minimum_state(&roger, &table, &settings);
        assert_eq!(ms.lags.len(), 4);
        for kv in [0.0, 0.03, 0.33, 1.7, 5.0] {
            let (r, m, exact) = (roger.eval(kv), ms.eval(kv), q(kv));
            assert!(
                (&r - &m).norm() <= 1e-12 * exact.norm().max(1.0),
                "k {kv}: {r} against {m}"
            );
            assert!(
                (&m - &exact).norm() <= 1e-8 * exact.norm().max(1.0),
                "k {kv}: {m} against {exact}"
            );
        }
    }
}
