//! Continuous state space of the coupled plate-exciter rig (paper eqs 13-17, corrected forms of
//! docs/physics.md).
//!
//! States x = [q̇ (n); q (n); I (j)], inputs u = amplifier voltages V (j),
//! outputs y = [point displacement; point velocity; point acceleration; exciter force; coil current]
//! (j each). The rod is rigid: x' = Φ_m q (eq 12) and f' = −f (eq 10).
//!
//!   M̃ q̈ + C̃ q̇ + K̃ q = Φ_mᵀ K_f I                     (eq 14; eq 15's sign on I is a typo)
//!   L İ = −R I − K_f Φ_m q̇ + G_V V                   (eq 15, third row)
//!   f = K_f I − m Φ_m q̈ − c Φ_m q̇ − k Φ_m q           (eq 16-17, force on the structure)

use super::design::{RigDesign, RigDesignError};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Which block of the output vector a row belongs to; the order of `OutputKind::ALL` is the
/// order of the blocks in `y`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum OutputKind {
    PointDisplacement,
    PointVelocity,
    PointAcceleration,
    ExciterForce,
    CoilCurrent,
}

impl OutputKind {
    pub const ALL: [OutputKind; 5] = [
        OutputKind::PointDisplacement,
        OutputKind::PointVelocity,
        OutputKind::PointAcceleration,
        OutputKind::ExciterForce,
        OutputKind::CoilCurrent,
    ];

    pub fn block(self) -> usize {
        self as usize
    }
}

#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigStateSpace {
    pub n_modes: usize,
    pub n_exciters: usize,
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
}

impl RigStateSpace {
    pub fn n_states(&self) -> usize {
        2 * self.n_modes + self.n_exciters
    }

    pub fn n_outputs(&self) -> usize {
        OutputKind::ALL.len() * self.n_exciters
    }

    /// Row of output `kind` for exciter `i` (0-based) in `y`.
    pub fn output_row(&self, kind: OutputKind, i: usize) -> usize {
        kind.block() * self.n_exciters + i
    }

    #[allow(non_snake_case)]
    pub fn from_design(design: &RigDesign) -> Result<Self, RigDesignError> {
        design.validate()?;
        let n = design.n_modes();
        let j = design.n_exciters();
        let phi_m = design.point_mode_shapes();

        // Modal matrices (eq 3), shared with the flutter stage.
        let g = design.modal.generalised_matrices(n);
        let (mut M_t, mut C_t, mut K_t) = (g.mass, g.damping, g.stiffness);
        let diag = |f: &dyn Fn(&crate::exciters::ExciterParams) -> f64| {
            DMatrix::from_diagonal(&DVector::from_iterator(j, design.exciters.iter().map(|e| f(&e.params))))
        };
        let m = diag(&|p| p.mass_kg);
        let c = diag(&|p| p.damping_n_s_m);
        let k = diag(&|p| p.stiffness_n_m);
        let K_f = diag(&|p| p.force_constant_n_a);
        let R = diag(&|p| p.resistance_ohm);
        let L_inv = diag(&|p| 1.0 / p.inductance_h);
        let G_V = diag(&|p| p.amplifier_gain);

        // M̃, C̃, K̃ (eq 13-14): the rod adds its mass, damping and stiffness at the points.
        M_t += phi_m.transpose() * &m * &phi_m;
        C_t += phi_m.transpose() * &c * &phi_m;
        K_t += phi_m.transpose() * &k * &phi_m;
        let chol = M_t.clone().cholesky().ok_or_else(|| {
            super::design::design_error(
                "modal.modes",
                "modal masses",
                "coupled mass matrix M̃ is not positive definite",
            )
        })?;
        let Minv_C = chol.solve(&C_t);
        let Minv_K = chol.solve(&K_t);
        let Minv_PhiT_Kf = chol.solve(&(phi_m.transpose() * &K_f));

        let ns = 2 * n + j;
        let mut a = DMatrix::<f64>::zeros(ns, ns);
        // q̈ rows
        a.view_mut((0, 0), (n, n)).copy_from(&(-&Minv_C));
        a.view_mut((0, n), (n, n)).copy_from(&(-&Minv_K));
        a.view_mut((0, 2 * n), (n, j)).copy_from(&Minv_PhiT_Kf);
        // q̇ = q̇
        a.view_mut((n, 0), (n, n)).fill_with_identity();
        // İ rows
        a.view_mut((2 * n, 0), (j, n)).copy_from(&(-(&L_inv * &K_f * &phi_m)));
        a.view_mut((2 * n, 2 * n), (j, j)).copy_from(&(-(&L_inv * &R)));

        let mut b = DMatrix::<f64>::zeros(ns, j);
        b.view_mut((2 * n, 0), (j, j)).copy_from(&(&L_inv * &G_V));

        let qdd_rows = a.rows(0, n).clone_owned(); // q̈ = A_qdd x (no feed-through: D = 0)
        let mut cm = DMatrix::<f64>::zeros(5 * j, ns);
        let acc = &phi_m * &qdd_rows;
        cm.view_mut((0, n), (j, n)).copy_from(&phi_m); // displacement Φ_m q
        cm.view_mut((j, 0), (j, n)).copy_from(&phi_m); // velocity Φ_m q̇
        cm.view_mut((2 * j, 0), (j, ns)).copy_from(&acc); // acceleration Φ_m q̈
                                                          // force f = K_f I − m Φ_m q̈ − c Φ_m q̇ − k Φ_m q (eq 17)
        let mut force = -(&m * &acc);
        {
            let mut fv = force.view_mut((0, 0), (j, n));
            fv -= &c * &phi_m;
        }
        {
            let mut fq = force.view_mut((0, n), (j, n));
            fq -= &k * &phi_m;
        }
        {
            let mut fi = force.view_mut((0, 2 * n), (j, j));
            fi += &K_f;
        }
        cm.view_mut((3 * j, 0), (j, ns)).copy_from(&force);
        cm.view_mut((4 * j, 2 * n), (j, j)).fill_with_identity(); // coil current

        Ok(RigStateSpace {
            n_modes: n,
            n_exciters: j,
            a,
            b,
            c: cm,
        })
    }

    /// Eigenvalues of A (coupled rig poles) in the upper half-plane, sorted by natural frequency
    /// (real poles included). An error, not a hang, when A is not finite or the QR iteration stalls.
    pub fn poles(&self) -> Result<Vec<nalgebra::Complex<f64>>, crate::linalg::EigenError> {
        let mut p: Vec<_> = crate::linalg::eigenvalues(&self.a, "rig state matrix A")?
            .into_iter()
            .filter(|z| z.im >= 0.0)
            .collect();
        p.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
        Ok(p)
    }
}

impl RigStateSpace {
    /// As a plain LTI system (inputs the amplifier voltages, outputs `y` in `OutputKind::ALL` block order;
    /// no feed-through).
    pub fn lti(&self) -> crate::lti::StateSpace {
        crate::lti::StateSpace {
            a: self.a.clone(),
            b: self.b.clone(),
            c: self.c.clone(),
            d: DMatrix::zeros(self.c.nrows(), self.b.ncols()),
        }
    }
}
