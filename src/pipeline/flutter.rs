//! The flutter stage's input from a case: solver settings from `[flutter]`, the modes, GAFs and
//! RFA, then the solution.

use super::{aero_section, gaf_set_for, modal_model};
use crate::case::{flutter_section, CaseError, LoadedCase};
use crate::flutter::FlutterSettings;
use crate::structure::modal_model::ModalModel;

/// The solver settings of a case's `[flutter]` (checked first, every error at its key).
pub fn flutter_settings(lc: &LoadedCase) -> Result<FlutterSettings, CaseError> {
    flutter_section::validate(lc)?;
    let f = flutter_section::section(lc)?;
    let aero = lc.aero_section()?;
    Ok(FlutterSettings {
        density: f.density(aero),
        velocities_m_s: f.velocities_m_s(),
        mach: f.mach_list(aero),
        methods: f.methods.clone(),
        k_points: f.k_points,
        delay_s: 0.0,
    })
}

/// Everything a flutter run produced: the inputs it was solved from and the report.
pub struct FlutterRun {
    pub modal: ModalModel,
    pub gaf: crate::aero::GafSet,
    pub rfa: Option<crate::aero::rfa::RfaSet>,
    pub settings: crate::flutter::FlutterSettings,
    pub structure: crate::flutter::StructuralMatrices,
    pub report: crate::flutter::FlutterReport,
    /// Seconds spent in modes, aerodynamics (GAFs + RFA) and the flutter solution.
    pub timing_s: [f64; 3],
}

/// The case's flutter solution (`[flutter]`): modes, GAFs, the RFA when the state-space method
/// is asked for, then every method at every Mach number. The structure is the GAF set's modes
/// (the first `aero.n_modes`).
pub fn flutter(lc: &LoadedCase, progress: &(dyn Fn(&str, usize, usize) + Sync)) -> Result<FlutterRun, CaseError> {
    use std::time::Instant;
    let mut settings = flutter_settings(lc)?;
    let t0 = Instant::now();
    let modal = modal_model(lc)?;
    let t1 = Instant::now();
    let gaf = gaf_set_for(lc, &modal)?;
    let rfa = if settings.methods.contains(&crate::flutter::Method::StateSpace) {
        let a = aero_section(lc)?;
        match crate::aero::rfa::fit_gaf_set(&gaf, &a.rfa).map_err(|e| crate::case::aero_section::case_error(lc, e)) {
            Ok(r) => Some(r),
            // a failed RFA costs the state-space method only: p-k and k need no RFA
            Err(e) if settings.methods.len() > 1 => {
                eprintln!("warning: flutter method state_space left out, its RFA failed: {e}");
                settings.methods.retain(|m| *m != crate::flutter::Method::StateSpace);
                None
            }
            Err(e) => return Err(e),
        }
    } else {
        None
    };
    let t2 = Instant::now();
    let structure = crate::flutter::StructuralMatrices::from_modal(&modal, gaf.n_modes);
    let input = crate::flutter::FlutterInput {
        structure: &structure,
        gaf: &gaf,
        rfa: rfa.as_ref(),
        settings: &settings,
    };
    let report = crate::flutter::solve(&input, progress).map_err(|e| match e {
        crate::flutter::FlutterError::Invalid { field, value, reason } => lc.invalid(&field, value, reason),
        other => lc.invalid("flutter", "[flutter]", other.to_string()),
    })?;
    let t3 = Instant::now();
    Ok(FlutterRun {
        modal,
        gaf,
        rfa,
        settings,
        structure,
        report,
        timing_s: [
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            (t3 - t2).as_secs_f64(),
        ],
    })
}
