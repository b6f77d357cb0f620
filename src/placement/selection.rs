//! The placement handed to the loop: the j points, how they were chosen, and how well they resolve the modes.

use super::candidates::Candidates;
use super::efi::{effective_independence, efi_values};
use super::error::{invalid, PlacementError};
use crate::linalg::condition_number;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlacementMethod {
    /// Kammer's effective independence on the target modes (paper Sect. 3).
    Efi,
    /// Node ids given by the case or on the command line.
    ByHand,
    /// Exchanges from the EfI set minimising the DWT flutter-speed error under shape noise (spillover.rs).
    Spillover,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub node_id: u32,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    /// Final EfI value E_ii of this point among the chosen ones, over the target modes.
    pub efi: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    pub method: PlacementMethod,
    /// The modes EfI and the estimator resolve (the first `target_modes` of the structure).
    pub target_modes: usize,
    /// Chosen points, highest EfI first (the paper's P1, P2, ...).
    pub points: Vec<Point>,
    /// 2-norm condition number of Φ_j (points × target modes): the noise amplification of eq 27.
    pub cond_phi_j: f64,
    /// ln det(Φ_jᵀΦ_j), the Fisher information of eq 25 with σ = 1.
    pub fisher_log_det: f64,
    /// The spillover-aware search's account of the set (its speed and frequency errors, the sets it turned
    /// away); None for EfI and points by hand.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub search: Option<super::spillover::SpilloverSummary>,
}

impl Placement {
    pub fn node_ids(&self) -> Vec<u32> {
        self.points.iter().map(|p| p.node_id).collect()
    }
}

fn target_columns(c: &Candidates, target_modes: usize) -> Result<DMatrix<f64>, PlacementError> {
    if target_modes == 0 || target_modes > c.phi.ncols() {
        return Err(invalid(
            "placement.target_modes",
            target_modes,
            format!("must be in 1..={} (the structure's modes)", c.phi.ncols()),
        ));
    }
    Ok(c.phi.columns(0, target_modes).into_owned())
}

pub(super) fn build(
    c: &Candidates,
    phi: &DMatrix<f64>,
    rows: &[usize],
    method: PlacementMethod,
    target_modes: usize,
) -> Result<Placement, PlacementError> {
    let (efi, fisher_log_det) = efi_values(phi, rows).ok_or_else(|| {
        invalid(
            "points",
            format!("{:?}", rows.iter().map(|&r| c.node_ids[r]).collect::<Vec<_>>()),
            format!("these points cannot tell the {target_modes} target modes apart (Φ_jᵀΦ_j is singular)"),
        )
    })?;
    let cond_phi_j = condition_number(&phi.select_rows(rows), "Φ_j of the chosen points")?;
    let mut points: Vec<Point> = rows
        .iter()
        .zip(&efi)
        .map(|(&r, &e)| {
            let [x, y, z] = c.coordinates_m[r];
            Point {
                node_id: c.node_ids[r],
                x_m: x,
                y_m: y,
                z_m: z,
                efi: e,
            }
        })
        .collect();
    points.sort_by(|a, b| b.efi.total_cmp(&a.efi));
    Ok(Placement {
        method,
        target_modes,
        points,
        cond_phi_j,
        fisher_log_det,
        search: None,
    })
}

/// `j` points by effective independence over the first `target_modes` modes.
pub fn efi_placement(c: &Candidates, j: usize, target_modes: usize) -> Result<Placement, PlacementError> {
    let phi = target_columns(c, target_modes)?;
    let s = effective_independence(&phi, j)?;
    build(c, &phi, &s.kept, PlacementMethod::Efi, target_modes)
}

/// Points given by node id; each must be a candidate (exist and move out of plane), none twice.
pub fn by_hand(c: &Candidates, nodes: &[u32], target_modes: usize) -> Result<Placement, PlacementError> {
    let phi = target_columns(c, target_modes)?;
    if nodes.len() < target_modes {
        return Err(invalid(
            "points",
            nodes.len(),
            format!("{target_modes} target modes need at least {target_modes} points"),
        ));
    }
    let mut rows = Vec::with_capacity(nodes.len());
    for (k, &id) in nodes.iter().enumerate() {
        let field = format!("points[{}]", k + 1);
        if nodes[..k].contains(&id) {
            return Err(invalid(&field, id, "node given twice"));
        }
        let r = c.index_of(id).ok_or_else(|| invalid(&field, id, c.why_not(id)))?;
        rows.push(r);
    }
    build(c, &phi, &rows, PlacementMethod::ByHand, target_modes)
}
