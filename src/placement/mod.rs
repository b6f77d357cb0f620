//! Placement of the j measurement/excitation points (paper Sect. 3, eqs 22-26).
//!
//! The DWT measures and excites at the same j points. The modal coordinates are estimated from the
//! point measurements by least squares, q̂ = (Φ_jᵀΦ_j)⁻¹Φ_jᵀU (eq 27), whose covariance under white
//! sensor noise is σ²(Φ_jᵀΦ_j)⁻¹ (eqs 23-25): the Fisher information Φ_jᵀΦ_j should be as large as
//! possible. Kammer's effective independence (EfI) deletes, one at a time, the candidate DOF with the
//! smallest diagonal of E = Φ(ΦᵀΦ)⁻¹Φᵀ (eq 26) until j remain.
//!
//! Candidates are the out-of-plane translation (tz) of every node of the modal model that moves in at
//! least one mode (a node clamped in tz has a zero row and is no candidate), or a list given by hand; or
//! points on the lifting surface (the aero boxes' centres) whose shapes come through the aero spline
//! (`Candidates::on_surface`, src/placement/skin.rs), which a stick model's beam nodes need.
//! Plain data in ([`Candidates`]), plain data out ([`Placement`]).

pub mod candidates;
pub mod efi;
pub mod error;
pub mod selection;
pub mod skin;
pub mod spillover;

pub use candidates::{Candidates, PointSpline};
pub use efi::{effective_independence, EfiSelection};
pub use error::PlacementError;
pub use selection::{by_hand, efi_placement, Placement, PlacementMethod, Point};
pub use skin::SURFACE_POINT_ID_BASE;
pub use spillover::{spillover_placement, FlutterTarget, SpilloverResult, SpilloverSettings};
