//! Glue from a case to each stage's input data. Stages never read the case themselves.

use crate::case::{builtin, CaseError, LoadedCase};
use crate::rig::{ExciterPlacement, RigDesign};
use crate::structure::modal_model::ModalModel;

mod candidates;
pub mod dwt_loop;
mod flutter;
pub mod fmu_family;
mod loop_rate;
mod rig;
pub use candidates::{candidate_choice, candidates};
pub use flutter::{flutter, flutter_settings, FlutterRun};

/// The modal model a case names, truncated to `n_modes` and with its damping override.
pub fn modal_model(lc: &LoadedCase) -> Result<ModalModel, CaseError> {
    Ok(modal_and_fe(lc)?.0)
}

/// The modal model and, for an `[fe]` case, the FE analysis it came from (its constraints).
pub fn modal_and_fe(lc: &LoadedCase) -> Result<(ModalModel, Option<FeAnalysis>), CaseError> {
    let s = &lc.case.structure;
    if lc.case.fe.is_some() {
        let fe = fe_analysis(lc, None)?;
        let mut model = fe.modal.clone();
        if let Some(z) = s.damping_ratio {
            for m in &mut model.modes {
                m.damping_ratio = z;
            }
        }
        return Ok((model, Some(fe)));
    }
    let spec = s.modal_model.as_deref().unwrap_or_default();
    let looks_like_path = spec.ends_with(".json") || spec.contains('/');
    let model = if looks_like_path {
        let path = match lc.base_dir() {
            Some(dir) if std::path::Path::new(spec).is_relative() => dir.join(spec),
            _ => std::path::PathBuf::from(spec),
        };
        ModalModel::from_json_file(&path).map_err(|e| lc.invalid("structure.modal_model", spec, e.to_string()))?
    } else {
        let b = builtin::modal_model(spec).ok_or_else(|| {
            lc.invalid(
                "structure.modal_model",
                spec,
                format!(
                    "no such built-in modal model (built-in: {}); a file path must end in .json",
                    builtin::modal_model_names()
                ),
            )
        })?;
        ModalModel::from_json_str(b.text, &format!("builtin:{spec}"))
            .map_err(|e| lc.invalid("structure.modal_model", spec, e.to_string()))?
    };
    let mut model = match s.n_modes {
        Some(n) if n > model.n_modes() => {
            return Err(lc.invalid(
                "structure.n_modes",
                n,
                format!("the modal model '{}' has only {} modes", model.name, model.n_modes()),
            ))
        }
        Some(n) => model
            .truncated(n)
            .map_err(|e| lc.invalid("structure.n_modes", n, e.to_string()))?,
        None => model,
    };
    if let Some(z) = s.damping_ratio {
        for m in &mut model.modes {
            m.damping_ratio = z;
        }
    }
    Ok((model, None))
}

/// Modes computed from a case's `[fe]` section (`n_modes` from `[structure]`, default 12, or
/// the override), with the model, the FE modes and the modal model they give.
pub fn fe_analysis(lc: &LoadedCase, n_modes: Option<usize>) -> Result<FeAnalysis, CaseError> {
    use crate::structure::fe::FeError;
    let Some(section) = &lc.case.fe else {
        return Err(lc.invalid(
            "fe",
            "absent",
            "this case has no [fe] section (it reads structure.modal_model)",
        ));
    };
    let n = n_modes.or(lc.case.structure.n_modes).unwrap_or(12);
    let to_case = |e: FeError| match e {
        FeError::Invalid { field, value, reason } => lc.invalid(&field, value, reason),
        FeError::Singular { .. } => {
            let n = lc.case.fe.as_ref().map_or(0, |fe| fe.constraints.len());
            lc.invalid(
                "fe.constraints",
                format!("{n} [[fe.constraints]] tables"),
                e.to_string(),
            )
        }
        other => lc.invalid("fe", "", other.to_string()),
    };
    let fc = section
        .build_in(&lc.case.case.name, n, lc.base_dir())
        .map_err(to_case)?;
    let modes = crate::structure::fe::modal_analysis(&fc.model, &fc.settings).map_err(to_case)?;
    let description = format!(
        "FE modal analysis of case '{}' ({} nodes, {} shells, {} beams, {} masses; {} free DOFs): {}",
        lc.case.case.name,
        fc.model.nodes.len(),
        fc.model.shells.len(),
        fc.model.beams.len(),
        fc.model.masses.len(),
        modes.assembled.dof_map.n_free(),
        modes.method
    );
    let modal = modes
        .modal_model(
            &fc.model,
            &lc.case.case.name,
            &description,
            &fc.damping_ratios,
            &fc.output,
        )
        .map_err(to_case)?;
    Ok(FeAnalysis { case: fc, modes, modal })
}

/// What `fe_analysis` gives.
pub struct FeAnalysis {
    pub case: crate::structure::fe::case_section::FeCase,
    pub modes: crate::structure::fe::FeModes,
    pub modal: ModalModel,
}

/// The rig design: modes, exciter placements and parameters, internal step.
pub fn rig_design(lc: &LoadedCase) -> Result<RigDesign, CaseError> {
    let (modal, fe) = modal_and_fe(lc)?;
    let c = &lc.case;
    let mut exciters = Vec::new();
    for (i, e) in c.exciters.iter().enumerate() {
        rig::check_exciter(lc, i, &modal, fe.as_ref())?;
        exciters.push(ExciterPlacement {
            node_id: e.node,
            component: e.component,
            params: e.params(&c.exciter_defaults),
            shape: None,
        });
    }
    let design = RigDesign {
        name: c.case.name.clone(),
        modal,
        exciters,
        internal_step_s: c.rig.internal_step_s,
    };
    design
        .validate()
        .map_err(|e| lc.invalid(&design_key(&e.field), &e.value, e.reason.clone()))?;
    Ok(design)
}

/// Rig-design field names map onto case keys ("exciters[2].node" is the same in both).
fn design_key(field: &str) -> String {
    field.replace(".params", "")
}

/// The H∞ force-controller spec of a case (`[control]`, paper defaults when absent). With
/// `control.centre_on_flutter` the default W_P band is centred on the reference flutter
/// frequency, which runs the flutter stage first.
pub fn control_spec(lc: &LoadedCase) -> Result<crate::control::ControlSpec, CaseError> {
    control_spec_with(lc, None)
}

/// `control_spec` with the reference flutter frequency already known (no second flutter run).
pub fn control_spec_with(
    lc: &LoadedCase,
    flutter_frequency_hz: Option<f64>,
) -> Result<crate::control::ControlSpec, CaseError> {
    let mut spec = crate::case::control::spec(lc);
    if lc.control_section().centre_on_flutter {
        let key = "control.centre_on_flutter";
        if spec.w_p.centre_hz.is_some() {
            return Err(lc.invalid(
                key,
                true,
                "control.w_p.centre_hz is set too: give one centre, the number or the flutter frequency",
            ));
        }
        if lc.case.flutter.is_none() {
            return Err(lc.invalid(key, true, "needs a [flutter] section to compute the flutter frequency"));
        }
        if let Some(f) = flutter_frequency_hz {
            spec.w_p.centre_hz = Some(f);
            return Ok(spec);
        }
        let run = flutter(lc, &|_, _, _| {})?;
        let head = &run.report.results[0];
        let Some(f) = &head.flutter else {
            return Err(lc.invalid(
                key,
                true,
                format!(
                    "{}: widen flutter.velocity_range_m_s or centre W_P by control.w_p.centre_hz",
                    head.summary()
                ),
            ));
        };
        spec.w_p.centre_hz = Some(f.frequency_hz);
    }
    Ok(spec)
}

/// The case's `[aero]` section (an error naming the section when it has none).
pub fn aero_section(lc: &LoadedCase) -> Result<&crate::case::AeroSection, CaseError> {
    lc.aero_section()
}

/// The generalised aerodynamic forces of the case over its Mach and k lists.
pub fn gaf_set(lc: &LoadedCase) -> Result<crate::aero::GafSet, CaseError> {
    gaf_set_for(lc, &modal_model(lc)?)
}

/// The GAF set of the case on a modal model already at hand (saves a second FE analysis).
pub fn gaf_set_for(lc: &LoadedCase, modal: &ModalModel) -> Result<crate::aero::GafSet, CaseError> {
    let a = aero_section(lc)?;
    let n_modes = a.n_modes.unwrap_or(modal.n_modes());
    let err = |e| crate::case::aero_section::case_error(lc, e);
    let freqs: Vec<f64> = modal.modes.iter().take(n_modes).map(|m| m.frequency_hz).collect();
    match a.method {
        crate::case::aero_section::AeroMethod::Dlm => {
            let solver = crate::aero::model::dlm_solver(&a.surfaces, a.symmetry, a.kernel, a.b_ref_m(), modal, n_modes)
                .map_err(err)?;
            solver.gaf_set(&a.mach, &a.reduced_frequencies, &freqs).map_err(err)
        }
        crate::case::aero_section::AeroMethod::Strip => crate::aero::strip::gaf_set_for(
            &a.surfaces,
            a.symmetry,
            a.b_ref_m(),
            modal,
            n_modes,
            &a.mach,
            &a.reduced_frequencies,
            &freqs,
        )
        .map_err(err),
    }
}

/// The GAF set of the case and its minimum-state and Roger fits (the `[aero.rfa]` settings).
pub fn rfa_set(lc: &LoadedCase) -> Result<(crate::aero::GafSet, crate::aero::rfa::RfaSet), CaseError> {
    let gaf = gaf_set(lc)?;
    let a = aero_section(lc)?;
    let rfa = crate::aero::rfa::fit_gaf_set(&gaf, &a.rfa).map_err(|e| crate::case::aero_section::case_error(lc, e))?;
    Ok((gaf, rfa))
}
