//! What the flat shells share: the local frame of a (nearly) flat element, plane-stress and
//! bending constitutive matrices, and the rotation of local 6-DOF blocks to global axes.
//!
//! Local kinematics (Reissner-Mindlin): u(z) = u₀ + z β_x, v(z) = v₀ + z β_y with the normal's
//! rotations β_x = θ_y, β_y = −θ_x (θ the rotation vector). Membrane strains ε = (u_x, v_y,
//! u_y + v_x), curvatures κ = (β_x,x, β_y,y, β_x,y + β_y,x), transverse shear γ = (w_x + β_x,
//! w_y + β_y). N = D_m ε with D_m = E h/(1 − ν²) [1 ν 0; ν 1 0; 0 0 (1 − ν)/2], M = D_b κ with
//! D_b = D [same] and D = E h³ / (12 (1 − ν²)), Q = k G h γ with k = 5/6. In the thin limit the
//! shear strains vanish and β = −∇w: the Kirchhoff plate. A laminate (`laminate.rs`) gives the
//! general N = A ε + B κ, M = B ε + D κ, Q = A_s γ, in material axes turned into each element's.

use nalgebra::{DMatrix, Matrix2, Matrix3, Vector3};

use crate::structure::fe::error::{invalid, FeError};
use crate::structure::fe::laminate::{rotate_stiffness, shear_rotation, Laminate};
use crate::structure::fe::material::Material;

/// Shear correction factor.
pub const SHEAR_FACTOR: f64 = 5.0 / 6.0;

/// Drilling penalty γ/G (Hughes & Brezzi 1989): ½ γ h ∫ (θz − ½(v,x − u,y))² dA ties the drilling
/// rotation to the in-plane rotation of the membrane, so a beam, spring or rotary inertia at a
/// shell node does not hinge about the shell normal. Rigid motions keep zero energy; the factor
/// is small enough to leave membrane and bending results unchanged (checked in the tests).
pub const DRILLING_FACTOR: f64 = 1e-3;

/// Orthonormal frame (rows e1, e2, e3 of `rotation`) and local 2-D node coordinates.
#[derive(Debug, Clone)]
pub struct ShellFrame {
    /// u_local = R u_global.
    pub rotation: Matrix3<f64>,
    pub local_xy: Vec<[f64; 2]>,
}

/// Frame of a triangle or quadrilateral: e3 along the normal (the cross product of the
/// diagonals for a quad), e1 along the first edge projected on the element plane. A quad whose
/// nodes lie off the mean plane by more than 1e-3 of its diagonal is rejected as warped.
pub fn frame(points: &[Vector3<f64>], key: &str) -> Result<ShellFrame, FeError> {
    let n = points.len();
    let centroid = points.iter().fold(Vector3::zeros(), |a, p| a + p) / n as f64;
    let normal = if n == 4 {
        (points[2] - points[0]).cross(&(points[3] - points[1]))
    } else {
        (points[1] - points[0]).cross(&(points[2] - points[0]))
    };
    let size = points
        .iter()
        .flat_map(|a| points.iter().map(move |b| (a - b).norm()))
        .fold(0.0, f64::max);
    if !(size > 0.0) || normal.norm() <= 1e-12 * size * size {
        return Err(invalid(
            format!("{key}.nodes"),
            "zero area",
            "the element's nodes are coincident or collinear",
        ));
    }
    let e3 = normal.normalize();
    for p in points {
        let off = (p - centroid).dot(&e3).abs();
        if off > 1e-3 * size {
            return Err(invalid(
                format!("{key}.nodes"),
                format!("warp {off:.3e} m"),
                "the element is not flat (nodes off its mean plane by more than 1e-3 of its size)",
            ));
        }
    }
    let edge = points[1] - points[0];
    let e1 = (edge - e3 * edge.dot(&e3)).normalize();
    let e2 = e3.cross(&e1);
    let rotation = Matrix3::from_rows(&[e1.transpose(), e2.transpose(), e3.transpose()]);
    let local_xy = points
        .iter()
        .map(|p| {
            let d = p - centroid;
            [d.dot(&e1), d.dot(&e2)]
        })
        .collect();
    Ok(ShellFrame { rotation, local_xy })
}

/// [1 ν 0; ν 1 0; 0 0 (1 − ν)/2] · factor.
pub fn plane_stress(factor: f64, nu: f64) -> Matrix3<f64> {
    Matrix3::new(1.0, nu, 0.0, nu, 1.0, 0.0, 0.0, 0.0, 0.5 * (1.0 - nu)) * factor
}

/// Section constants of a shell: N = A ε + B κ, M = B ε + D κ, Q = A_s γ (per unit width).
#[derive(Debug, Clone, Copy)]
pub struct ShellSection {
    /// A; isotropic E h / (1 − ν²) · [...]
    pub membrane: Matrix3<f64>,
    /// B (zero for an isotropic or symmetric section)
    pub coupling: Matrix3<f64>,
    /// D; isotropic E h³ / (12 (1 − ν²)) · [...]
    pub bending: Matrix3<f64>,
    /// A_s over (γ_xz, γ_yz); isotropic k G h · I
    pub shear: Matrix2<f64>,
    /// γ h with γ = DRILLING_FACTOR · G (G = A66 / h for a laminate)
    pub drilling: f64,
    /// ∫ρ dz
    pub areal_mass: f64,
    /// ∫ρ z dz (couples u with β_x and v with β_y in an unsymmetric laminate)
    pub mass_moment: f64,
    /// ∫ρ z² dz (ρ h³ / 12 isotropic)
    pub rotary_inertia: f64,
    /// The matrices are in material reference axes: the direction (global) projected on the
    /// element, turned by the angle (rad) about the normal. None: isotropic, any axes.
    pub axis: Option<([f64; 3], f64)>,
}

impl ShellSection {
    pub fn new(mat: &Material, h: f64) -> Self {
        let e = mat.youngs_modulus_pa;
        let nu = mat.poisson_ratio;
        let ks = SHEAR_FACTOR * mat.shear_modulus_pa() * h;
        ShellSection {
            membrane: plane_stress(e * h / (1.0 - nu * nu), nu),
            coupling: Matrix3::zeros(),
            bending: plane_stress(e * h.powi(3) / (12.0 * (1.0 - nu * nu)), nu),
            shear: Matrix2::new(ks, 0.0, 0.0, ks),
            drilling: DRILLING_FACTOR * mat.shear_modulus_pa() * h,
            areal_mass: mat.density_kg_m3 * h,
            mass_moment: 0.0,
            rotary_inertia: mat.density_kg_m3 * h.powi(3) / 12.0,
            axis: None,
        }
    }

    /// A laminate (or one orthotropic ply) of total thickness `h`, material axis `axis`
    /// (global direction) turned by `angle_deg` about the element normal (NASTRAN MAT8 with
    /// MCID-like projection and THETA).
    pub fn laminate(lam: &Laminate, h: f64, axis: [f64; 3], angle_deg: f64) -> Self {
        let abd = lam.abd(h, SHEAR_FACTOR);
        ShellSection {
            membrane: abd.a,
            coupling: abd.b,
            bending: abd.d,
            shear: abd.shear,
            drilling: DRILLING_FACTOR * abd.a[(2, 2)],
            areal_mass: abd.mass_moments[0],
            mass_moment: abd.mass_moments[1],
            rotary_inertia: abd.mass_moments[2],
            axis: Some((axis, angle_deg.to_radians())),
        }
    }

    /// The section in an element's local axes (rows of `rotation`: e1, e2, e3).
    pub fn in_frame(&self, rotation: &Matrix3<f64>, key: &str) -> Result<ShellSection, FeError> {
        let Some((dir, angle)) = self.axis else {
            return Ok(*self);
        };
        let d = Vector3::from(dir);
        let local = rotation * d;
        if !(local.x.hypot(local.y) > 1e-6 * d.norm()) {
            return Err(invalid(
                format!("{key}.material_axis"),
                format!("{dir:?}"),
                "the material axis is normal to the element (it must have a component in the plate)",
            ));
        }
        let phi = local.y.atan2(local.x) + angle;
        let r = shear_rotation(phi);
        Ok(ShellSection {
            membrane: rotate_stiffness(&self.membrane, phi),
            coupling: rotate_stiffness(&self.coupling, phi),
            bending: rotate_stiffness(&self.bending, phi),
            shear: r.transpose() * self.shear * r,
            axis: None,
            ..*self
        })
    }

    /// A, D, B (None when zero) and A_s padded to 3 × 3, as the element integrals take them.
    pub fn stiffness_blocks(&self) -> SectionBlocks {
        let dm = |m: &Matrix3<f64>| DMatrix::from_fn(3, 3, |i, j| m[(i, j)]);
        let s = &self.shear;
        SectionBlocks {
            membrane: dm(&self.membrane),
            bending: dm(&self.bending),
            coupling: (self.coupling != Matrix3::zeros()).then(|| {
                let mut m = DMatrix::zeros(6, 6);
                m.view_mut((0, 0), (3, 3)).copy_from(&self.membrane);
                m.view_mut((0, 3), (3, 3)).copy_from(&self.coupling);
                m.view_mut((3, 0), (3, 3)).copy_from(&self.coupling.transpose());
                m.view_mut((3, 3), (3, 3)).copy_from(&self.bending);
                m
            }),
            shear: dm(&Matrix3::new(
                s[(0, 0)],
                s[(0, 1)],
                0.0,
                s[(1, 0)],
                s[(1, 1)],
                0.0,
                0.0,
                0.0,
                0.0,
            )),
        }
    }
}

/// A section's stiffness matrices in the form the elements integrate.
pub struct SectionBlocks {
    pub membrane: DMatrix<f64>,
    pub bending: DMatrix<f64>,
    /// [A B; B D] (6 × 6) when B ≠ 0: then membrane and bending go as one product.
    pub coupling: Option<DMatrix<f64>>,
    pub shear: DMatrix<f64>,
}

impl SectionBlocks {
    /// Adds (B_mᵀ A B_m + B_bᵀ D B_b + B_mᵀ B B_b + B_bᵀ B B_m + B_sᵀ A_s B_s) · w. Without B the
    /// sum runs in the order it always has (bit-identical modes of isotropic models).
    pub fn add(&self, k: &mut DMatrix<f64>, bm: &DMatrix<f64>, bb: &DMatrix<f64>, bs: &DMatrix<f64>, w: f64) {
        self.add_membrane_bending(k, bm, bb, w);
        add_btdb(k, bs, &self.shear, w);
    }

    pub fn add_membrane_bending(&self, k: &mut DMatrix<f64>, bm: &DMatrix<f64>, bb: &DMatrix<f64>, w: f64) {
        match &self.coupling {
            None => {
                add_btdb(k, bm, &self.membrane, w);
                add_btdb(k, bb, &self.bending, w);
            }
            Some(abd) => {
                let mut b = DMatrix::zeros(6, bm.ncols());
                b.rows_mut(0, 3).copy_from(bm);
                b.rows_mut(3, 3).copy_from(bb);
                add_btdb(k, &b, abd, w);
            }
        }
    }
}

/// Adds the consistent mass of one integration point: shape values `n`, weight `w` (area).
/// u(z) = u₀ + z θy, v(z) = v₀ − z θx: I0 on u, v, w; I2 on θx, θy; I1 couples u-θy (+), v-θx (−).
pub fn add_mass(m: &mut DMatrix<f64>, n: &[f64], section: &ShellSection, w: f64) {
    for a in 0..n.len() {
        for b in 0..n.len() {
            let nn = n[a] * n[b] * w;
            for d in [U, V, W] {
                m[(6 * a + d, 6 * b + d)] += section.areal_mass * nn;
            }
            for d in [TX, TY] {
                m[(6 * a + d, 6 * b + d)] += section.rotary_inertia * nn;
            }
            if section.mass_moment != 0.0 {
                let i1 = section.mass_moment * nn;
                m[(6 * a + U, 6 * b + TY)] += i1;
                m[(6 * a + TY, 6 * b + U)] += i1;
                m[(6 * a + V, 6 * b + TX)] -= i1;
                m[(6 * a + TX, 6 * b + V)] -= i1;
            }
        }
    }
}

/// Local DOF offsets within a node's 6: u, v, w, θx, θy, θz.
pub const U: usize = 0;
pub const V: usize = 1;
pub const W: usize = 2;
pub const TX: usize = 3;
pub const TY: usize = 4;
pub const TZ: usize = 5;

/// Kᵍ = Tᵀ Kˡ T with T = diag(R, R, ...) over every 3-vector block.
pub fn to_global(local: &DMatrix<f64>, r: &Matrix3<f64>) -> DMatrix<f64> {
    let n = local.nrows();
    let mut t = DMatrix::zeros(n, n);
    for b in 0..n / 3 {
        t.view_mut((3 * b, 3 * b), (3, 3)).copy_from(r);
    }
    t.transpose() * local * t
}

/// Adds Bᵀ D B · w to `k` where B is r×n and D r×r.
pub fn add_btdb(k: &mut DMatrix<f64>, b: &DMatrix<f64>, d: &DMatrix<f64>, w: f64) {
    let db = d * b;
    k.gemm_tr(w, b, &db, 1.0);
}

/// Adds the drilling penalty γh (θz − ½(v,x − u,y))² · w at one point to `k`.
pub fn add_drilling(k: &mut DMatrix<f64>, n: &[f64], nx: &[f64], ny: &[f64], gamma_h: f64, w: f64) {
    let cols = k.ncols();
    let mut b = DMatrix::zeros(1, cols);
    for a in 0..n.len() {
        b[(0, 6 * a + TZ)] = n[a];
        b[(0, 6 * a + V)] = -0.5 * nx[a];
        b[(0, 6 * a + U)] = 0.5 * ny[a];
    }
    k.gemm_tr(gamma_h * w, &b, &b, 1.0);
}

/// J = [x_r y_r; x_s y_s] of an isoparametric element from its nodes' local (x, y) and ∂N/∂r, ∂N/∂s.
pub fn jacobian(xy: &[[f64; 2]], nr: &[f64], ns: &[f64]) -> nalgebra::Matrix2<f64> {
    let mut j = nalgebra::Matrix2::zeros();
    for ((p, r), s) in xy.iter().zip(nr).zip(ns) {
        j[(0, 0)] += r * p[0];
        j[(0, 1)] += r * p[1];
        j[(1, 0)] += s * p[0];
        j[(1, 1)] += s * p[1];
    }
    j
}

/// Row of the covariant shear strain along natural direction `d` (0: r, 1: s), over 6 DOFs per
/// node: γ_d = Σ N_a,d w_a + N_a (θy_a x_d − θx_a y_d), with N, ∂N/∂r, ∂N/∂s at the point.
pub fn covariant_shear_row(row: &mut [f64], j: &nalgebra::Matrix2<f64>, n: &[f64], nr: &[f64], ns: &[f64], d: usize) {
    let (nd, xd, yd) = if d == 0 {
        (nr, j[(0, 0)], j[(0, 1)])
    } else {
        (ns, j[(1, 0)], j[(1, 1)])
    };
    row.fill(0.0);
    for a in 0..n.len() {
        row[6 * a + W] = nd[a];
        row[6 * a + TY] = n[a] * xd;
        row[6 * a + TX] = -n[a] * yd;
    }
}
