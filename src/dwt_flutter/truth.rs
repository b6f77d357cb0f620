//! The truth a DWT loop is measured against: every mode the case's structure carries, their GAFs at the
//! flutter Mach number, and the reference flutter point solved on that same truth.

use super::point::{FlutterPoint, NeutralPointSolver};
use crate::aero::GafSet;
use crate::flutter::gaf_spline::GafSpline;
use crate::flutter::structure::Structure;
use crate::flutter::{Crossing, FlutterError, FlutterInput, FlutterSettings, StructuralMatrices};
use crate::structure::modal_model::ModalModel;

pub struct Truth {
    pub modal: ModalModel,
    pub structure: StructuralMatrices,
    pub gaf: GafSet,
    /// p-k only, at `mach`.
    pub settings: FlutterSettings,
    pub mach: f64,
    pub st: Structure,
    pub spline: GafSpline,
    /// The reference flutter onset (p-k on the truth).
    pub reference: Crossing,
    /// The same point refined as a neutral point (the continuation's start).
    pub start: FlutterPoint,
}

impl Truth {
    /// `modal` and `gaf` with the same n modes; `settings` the case's flutter settings (the first Mach number
    /// is the one studied, with fixed density).
    pub fn new(modal: ModalModel, gaf: GafSet, settings: &FlutterSettings) -> Result<Truth, FlutterError> {
        let mut settings = settings.clone();
        settings.methods = vec![crate::flutter::Method::Pk];
        let mach = *settings
            .mach
            .first()
            .ok_or_else(|| crate::flutter::error::invalid("flutter.mach", "[]", "name a Mach number"))?;
        settings.mach = vec![mach];
        let structure = StructuralMatrices::from_modal(&modal, gaf.n_modes);
        let input = FlutterInput {
            structure: &structure,
            gaf: &gaf,
            rfa: None,
            settings: &settings,
        };
        let report = crate::flutter::solve(&input, &|_, _, _| {})?;
        let reference = report.results[0].flutter.clone().ok_or_else(|| {
            crate::flutter::error::invalid(
                "flutter.velocity_range_m_s",
                format!("{:?}", report.results[0].velocity_range_m_s),
                format!(
                    "the {}-mode truth does not flutter in this range, so there is no reference to measure the DWT against",
                    gaf.n_modes
                ),
            )
        })?;
        let st = structure.build()?;
        let mi = gaf.mach.iter().position(|m| (m - mach).abs() < 1e-12).unwrap_or(0);
        let q: Vec<_> = (0..gaf.k.len()).map(|i| gaf.q_matrix(mi, i)).collect();
        let spline = GafSpline::new(&gaf.k, &q)?;
        let mut truth = Truth {
            modal,
            structure,
            gaf,
            settings,
            mach,
            st,
            spline,
            start: FlutterPoint {
                velocity_m_s: reference.velocity_m_s,
                omega_rad_s: 2.0 * std::f64::consts::PI * reference.frequency_hz,
            },
            reference,
        };
        // keep the p-k onset unless Newton lands on the same point, refined (not on another root)
        if let Some(p) = truth.solver().refine(truth.start) {
            let close = (p.velocity_m_s / truth.start.velocity_m_s - 1.0).abs() < 1e-3
                && (p.omega_rad_s / truth.start.omega_rad_s - 1.0).abs() < 1e-2;
            if close {
                truth.start = p;
            }
        }
        Ok(truth)
    }

    pub fn n_modes(&self) -> usize {
        self.gaf.n_modes
    }

    pub fn solver(&self) -> NeutralPointSolver<'_> {
        NeutralPointSolver {
            m: &self.st.m,
            c: &self.st.c,
            k: &self.st.k,
            spline: &self.spline,
            b_ref_m: self.gaf.b_ref_m,
            density_kg_m3: self.reference.density_kg_m3,
        }
    }

    /// Full p-k sweep of a loop's GAF set with the loop's delay over the truth's velocity range: every branch,
    /// so an instability of another mode (a delay destabilises high-frequency modes) is seen too.
    pub fn pk(&self, gaf: &GafSet, delay_s: f64) -> Result<crate::flutter::MethodResult, FlutterError> {
        let mut settings = self.settings.clone();
        settings.delay_s = delay_s;
        let input = FlutterInput {
            structure: &self.structure,
            gaf,
            rfa: None,
            settings: &settings,
        };
        Ok(crate::flutter::solve(&input, &|_, _, _| {})?.results.remove(0))
    }
}

/// The truth's k list: the case's, continued geometrically (factor about 1.4) up to `margin` times the
/// reduced frequency of `f_top_hz` at the lowest speed `v_lo_m_s`, so the loop's aero model is fitted over its
/// bandwidth at every speed of the range and the truth's higher branches are not extrapolated.
pub fn loop_k_list(case_k: &[f64], f_top_hz: f64, v_lo_m_s: f64, b_ref_m: f64, margin: f64) -> Vec<f64> {
    let mut k = case_k.to_vec();
    let k_top = margin * 2.0 * std::f64::consts::PI * f_top_hz * b_ref_m / v_lo_m_s;
    let last = k.last().cloned().unwrap_or(0.0);
    if last > 0.0 && k_top > last * 1.05 {
        let steps = ((k_top / last).ln() / 1.4f64.ln()).ceil().max(1.0) as usize;
        let r = (k_top / last).powf(1.0 / steps as f64);
        for i in 1..=steps {
            k.push(last * r.powi(i as i32));
        }
    }
    k
}
