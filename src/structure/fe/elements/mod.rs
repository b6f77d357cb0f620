//! Element matrices in global axes, DOF order per node (tx, ty, tz, rx, ry, rz).

pub mod beam;
pub mod mass;
pub mod mitc3;
pub mod mitc4;
pub mod shell;
pub mod spring;

use nalgebra::DMatrix;

/// Stiffness and mass of one element over its nodes' 6 DOFs each, in global axes.
#[derive(Debug, Clone)]
pub struct ElementMatrices {
    pub k: DMatrix<f64>,
    pub m: DMatrix<f64>,
}
