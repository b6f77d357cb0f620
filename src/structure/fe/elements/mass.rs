//! Lumped rigid mass at a node with an offset and rotary inertia.
//!
//! The mass centre sits at `r` from the node: its motion is u_c = u + θ × r = u − [r]× θ.
//! Kinetic energy ½ m |u̇_c|² + ½ θ̇ᵀ I_c θ̇ gives M = Tᵀ diag(m I₃, I_c) T with
//! T = [I₃ −[r]×; 0 I₃]:
//! ```text
//! M = [ m I₃      −m [r]×
//!       m [r]×    I_c − m [r]×[r]× ]     (the parallel-axis theorem in the lower block)
//! ```

use nalgebra::{DMatrix, Matrix3, Vector3};

use super::beam::skew;

/// 6×6 mass over the node's DOFs. `inertia` = [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the mass centre.
pub fn matrix(mass_kg: f64, offset: Vector3<f64>, inertia: [f64; 6]) -> DMatrix<f64> {
    let s = skew(&offset);
    let ic = Matrix3::new(
        inertia[0], inertia[3], inertia[4], inertia[3], inertia[1], inertia[5], inertia[4], inertia[5], inertia[2],
    );
    let mut m = DMatrix::zeros(6, 6);
    for i in 0..3 {
        m[(i, i)] = mass_kg;
    }
    let upper = -s * mass_kg;
    let lower = ic - s * s * mass_kg;
    for i in 0..3 {
        for j in 0..3 {
            m[(i, 3 + j)] = upper[(i, j)];
            m[(3 + j, i)] = upper[(i, j)];
            m[(3 + i, 3 + j)] = lower[(i, j)];
        }
    }
    m
}
