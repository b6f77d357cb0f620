//! The case's candidate points (`[loop] candidates`): the structure's nodes, or points on the lifting
//! surface through the aero spline. Every loop stage gets its shapes from this `Candidates` data.

use crate::case::loop_section::CandidateChoice;
use crate::case::{CaseError, LoadedCase};
use crate::placement::{Candidates, PlacementError};
use crate::structure::modal_model::ModalModel;

/// The choice in effect: the case's, else "surface" when an aero surface hangs on a beam spline (a stick
/// model, whose beam nodes' tz cannot see torsion), else "structure".
pub fn candidate_choice(lc: &LoadedCase) -> CandidateChoice {
    lc.case.dwt_loop.candidates.unwrap_or_else(|| {
        let stick = lc
            .case
            .aero
            .as_ref()
            .is_some_and(|a| a.surfaces.iter().any(|s| s.beam_spline.is_some()));
        if stick {
            CandidateChoice::Surface
        } else {
            CandidateChoice::Structure
        }
    })
}

/// The candidates of `modal` as the case selects them.
pub fn candidates(lc: &LoadedCase, modal: &ModalModel) -> Result<Candidates, CaseError> {
    let to_case = |e: PlacementError| match e {
        PlacementError::Invalid { field, value, reason } => lc.invalid(&field, value, reason),
        e => lc.invalid("loop.candidates", "surface", e.to_string()),
    };
    match candidate_choice(lc) {
        CandidateChoice::Structure => Candidates::out_of_plane(modal, None).map_err(to_case),
        CandidateChoice::Surface => {
            let Some(a) = lc.case.aero.as_ref() else {
                return Err(lc.invalid(
                    "loop.candidates",
                    "surface",
                    "surface points need the case's [aero] surfaces (their spline maps the modes there); add an [aero] section or set candidates = \"structure\"",
                ));
            };
            Candidates::on_surface(modal, &a.surfaces, a.symmetry).map_err(to_case)
        }
    }
}
