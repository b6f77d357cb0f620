//! The subsonic doublet-lattice method (Albano & Rodden 1969), in the formulation of Rodden,
//! Giesing & Kálmán 1971 (parabolic spanwise approximation of the kernel numerator, Laschka's
//! integral approximation) and Rodden, Taylor & McIntosh 1998 (quartic approximation, Desmarais'
//! integral approximation). Only the oscillatory increment of the kernel is integrated here; the
//! steady part comes from the vortex lattice (`aero::vlm`), as in NASTRAN and PanelAero.
//!
//! Top down: `aic` assembles D(M, k) = D0 + D1 + D2 and factors it; `kernel` evaluates the
//! incremental planar and nonplanar kernel numerators P1, P2 at a point of the doublet line;
//! `integrals` approximates Landahl's integrals I1, I2.

pub mod aic;
pub mod integrals;
pub mod kernel;

pub use aic::{Aic, DlmKernel};
