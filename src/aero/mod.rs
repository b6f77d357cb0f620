//! Unsteady aerodynamics: lifting-surface meshes, the steady vortex lattice, the doublet-lattice
//! method, the infinite-plate spline, generalised aerodynamic forces and their rational function
//! approximations (paper Sect. 2.4, eqs 19-21), plus Theodorsen strip theory behind the same
//! interface.
//!
//! Conventions (stated once, used everywhere in this module):
//! - Axes as in the modal model: x streamwise (aft), y spanwise (starboard), z up; SI units.
//! - Reduced frequency `k = ω b / V` with `b` the reference semi-chord of the [aero] section
//!   (NOT PanelAero's `k = ω/V`, which is our `k / b`). Laplace variable `p = s b / V`.
//! - A box is a trapezoid with corners 1 inboard leading edge, 2 inboard trailing edge,
//!   3 outboard trailing edge, 4 outboard leading edge, "inboard" meaning the end with the
//!   smaller spanwise coordinate along the surface. Its doublet (bound vortex) line runs along the
//!   1/4-chord line from the inboard to the outboard edge, its collocation (normalwash) point is
//!   at 3/4 chord of the midspan chord and its load point at 1/4 chord of it.
//! - Normal `n = (chord vector) × (span vector)`, pointing up for a left-to-right box.
//! - Normalwash `w` (dimensionless, velocity / V) is the component of the air's velocity relative to
//!   the surface along `n`: a surface with normal displacement `d(x, t)` sees
//!   `w = −(∂d/∂x + (1/V) ∂d/∂t)`, i.e. `w = −(∂d/∂x + i (k/b) d)` in harmonic motion (a wing at
//!   angle of attack α, nose up, has `w = +α`).
//! - Pressure jump `Δcp = (p_lower − p_upper)/q∞`, positive along `n` (lift).
//! - The normalwash matrix `D` (PanelAero's `Ajj`, NASTRAN's `AJJ`) gives the normalwash a unit
//!   `Δcp` on each box induces at each collocation point; the flow condition `D Δcp + w = 0`
//!   is solved with the LU factors of `D`: `Δcp = −D⁻¹ w`.
//! - Generalised force on mode i: `f̄_i = q∞ Σ_boxes d_i(load point) Δcp A`, so
//!   `Q(ik) = Φᵀ G_kᵀ S (−D⁻¹) W(ik) G Φ` (eq 20) with `W(ik) = −(∂/∂x + i k/b)`.

pub mod coefficients;
pub mod dlm;
pub mod error;
pub mod gaf;
pub mod geometry;
pub mod model;
pub mod point_spline;
pub mod rfa;
pub mod spline;
pub mod strip;
pub mod theodorsen;
pub mod vlm;

pub use error::AeroError;
pub use gaf::{GafSet, GafSolver};

pub use geometry::mesh::{AeroBox, AeroMesh, Spacing, Symmetry};
pub use geometry::surface::Surface;

/// Complex double, the scalar of every frequency-domain matrix here.
pub type C64 = nalgebra::Complex<f64>;
