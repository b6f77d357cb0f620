//! Where an exciter may go: on a node of the modal model, in a component it holds, and on a
//! DOF that moves. An exciter on a constrained DOF would push on ground (its force never reaches
//! the structure), so it is refused with the constraint that holds the DOF.

use super::FeAnalysis;
use crate::case::{CaseError, LoadedCase};
use crate::structure::modal_model::ModalModel;

/// Check exciter `i` (0-based) of the case against the modes and, for FE cases, the constraints.
pub fn check_exciter(lc: &LoadedCase, i: usize, modal: &ModalModel, fe: Option<&FeAnalysis>) -> Result<(), CaseError> {
    let e = &lc.case.exciters[i];
    let key = format!("exciters[{}].node", i + 1);
    let comp = e.component.name();
    // The [fe] constraints first: they say why the node is fixed.
    if let Some(fe) = fe {
        if let Some(c) = fe
            .case
            .model
            .constraints
            .iter()
            .find(|c| c.node == e.node && c.components.contains(&e.component))
        {
            let held: Vec<&str> = c.components.iter().map(|k| k.name()).collect();
            let what = if held.len() == 6 {
                "fully clamped"
            } else {
                "constrained"
            };
            return Err(lc.invalid(
                &key,
                e.node,
                format!(
                    "node {} is {what} by {} ({}), so exciters[{}].component = {comp} is a constrained DOF: \
                     the exciter would push on ground; move it to a free node",
                    e.node,
                    if c.key.is_empty() { "fe.constraints" } else { &c.key },
                    held.join(", "),
                    i + 1
                ),
            ));
        }
    }
    let Some(node) = modal.node_index(e.node) else {
        return Err(lc.invalid(
            &key,
            e.node,
            format!(
                "modal model '{}' has no such node (ids {}..={})",
                modal.name,
                modal.nodes.iter().map(|n| n.id).min().unwrap_or(0),
                modal.nodes.iter().map(|n| n.id).max().unwrap_or(0)
            ),
        ));
    };
    let Some(k) = modal.component_index(e.component) else {
        return Err(lc.invalid(
            &format!("exciters[{}].component", i + 1),
            comp,
            format!("modal model '{}' holds no such component", modal.name),
        ));
    };
    // Modal data carry no constraints: a DOF that no mode moves is the same thing.
    if modal.modes.iter().all(|m| m.shape[node][k] == 0.0) {
        return Err(lc.invalid(
            &key,
            e.node,
            format!(
                "every one of the {} mode shapes of '{}' is zero at node {} in {comp}: the modal data hold that DOF fixed \
                 (a clamped node), so the exciter would push on ground; move it to a node that moves",
                modal.n_modes(),
                modal.name,
                e.node
            ),
        ));
    }
    Ok(())
}
