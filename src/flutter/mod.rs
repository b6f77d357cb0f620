//! Flutter solutions on the full model (docs/physics.md, "flutter"): the p-k method, the k method and
//! the state-space eigen-sweep on the minimum-state RFA, with refined flutter onsets, static
//! divergence and V-g / V-f tables. Plain data in (`StructuralMatrices`, `GafSet`, `RfaSet`,
//! `FlutterSettings`), plain data out (`FlutterReport`).
//!
//! Conventions as in `aero`: k = ω b / V with b the GAF set's reference semi-chord,
//! f̄_aero = q∞ Q(ik) q; roots s = σ + iω (1/s), g = 2σ/ω.

pub mod aero_free;
pub mod atmosphere;
pub mod crossings;
pub mod error;
pub mod gaf_spline;
pub mod k_method;
pub mod pk;
pub mod result;
pub mod roots;
pub mod solve;
pub mod state_space;
pub mod structure;
pub mod tracking;

pub use atmosphere::Atmosphere;
pub use error::FlutterError;
pub use result::{AeroFreeBranch, Branch, Crossing, CrossingKind, Method, MethodResult, VgPoint, FLUTTER_FORMAT};
pub use solve::{solve, DensitySpec, FlutterInput, FlutterReport, FlutterSettings, MachDensity};
pub use structure::StructuralMatrices;

#[cfg(test)]
mod tests;
