//! Lifting-surface geometry: trapezoidal surfaces (what a case file says) and the box mesh the
//! panel methods work on.

pub mod mesh;
pub mod surface;
