//! Orthotropic plate material (NASTRAN MAT8) and laminates (PCOMP-like ply lists) by classical
//! lamination theory (Jones, Mechanics of Composite Materials, 2nd ed., §2.6, §4.2).
//!
//! Ply axes: 1 along the fibre, 2 across it in the plate, 3 the normal. Reduced stiffness
//! Q11 = E1/Δ, Q22 = E2/Δ, Q12 = ν12 E2/Δ, Q66 = G12, Δ = 1 − ν12 ν21, ν21 = ν12 E2/E1 (Jones
//! eq 2.93). A ply at angle θ (from the laminate's reference axis to fibre axis 1, about the
//! normal) has Q̄ = T_εᵀ Q T_ε with T_ε the engineering-strain rotation (ε₁₂ = T_ε ε_xy), which is
//! Jones eq 2.98 written as a product. Plies are listed from the bottom surface (z = −h/2) up,
//! as NASTRAN's PCOMP; then (Jones eq 4.22)
//!   A = Σ Q̄_k (z_k − z_{k−1}),  B = ½ Σ Q̄_k (z_k² − z_{k−1}²),  D = ⅓ Σ Q̄_k (z_k³ − z_{k−1}³),
//! transverse shear A_s = k Σ Q̄s_k (z_k − z_{k−1}) with Q̄s = Rᵀ diag(G13, G23) R (k = 5/6), and
//! the mass moments I0 = Σ ρ_k Δz, I1 = ½ Σ ρ_k Δ(z²), I2 = ⅓ Σ ρ_k Δ(z³).

use nalgebra::{Matrix2, Matrix3};
use serde::{Deserialize, Serialize};

use super::error::{invalid, FeError};

/// NASTRAN MAT8: an orthotropic material in plane stress, with its transverse shear moduli.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrthotropicMaterial {
    pub name: String,
    pub e1_pa: f64,
    pub e2_pa: f64,
    pub nu12: f64,
    pub g12_pa: f64,
    /// Transverse shear modulus in the 1-3 plane (NASTRAN G1Z).
    pub g13_pa: f64,
    /// Transverse shear modulus in the 2-3 plane (NASTRAN G2Z).
    pub g23_pa: f64,
    pub density_kg_m3: f64,
}

impl OrthotropicMaterial {
    /// `key` is where the material was given (e.g. `fe.orthotropic_materials[1]`).
    pub fn validate(&self, key: &str) -> Result<(), FeError> {
        for (name, v) in [
            ("e1_pa", self.e1_pa),
            ("e2_pa", self.e2_pa),
            ("g12_pa", self.g12_pa),
            ("g13_pa", self.g13_pa),
            ("g23_pa", self.g23_pa),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(format!("{key}.{name}"), v, "must be finite and > 0"));
            }
        }
        // positive definite in plane stress: ν12 ν21 = ν12² E2/E1 < 1
        let nu = self.nu12;
        if !(nu.is_finite() && nu * nu * self.e2_pa / self.e1_pa < 1.0) {
            return Err(invalid(
                format!("{key}.nu12"),
                nu,
                format!(
                    "needs ν12² E2/E1 < 1 (|ν12| < {:.4}) for a positive stiffness",
                    (self.e1_pa / self.e2_pa).sqrt()
                ),
            ));
        }
        if !(self.density_kg_m3.is_finite() && self.density_kg_m3 >= 0.0) {
            return Err(invalid(
                format!("{key}.density_kg_m3"),
                self.density_kg_m3,
                "must be finite and >= 0",
            ));
        }
        Ok(())
    }

    /// Reduced stiffness Q in ply axes (σ₁, σ₂, τ₁₂) = Q (ε₁, ε₂, γ₁₂).
    pub fn q(&self) -> Matrix3<f64> {
        let nu21 = self.nu12 * self.e2_pa / self.e1_pa;
        let d = 1.0 - self.nu12 * nu21;
        Matrix3::new(
            self.e1_pa / d,
            self.nu12 * self.e2_pa / d,
            0.0,
            self.nu12 * self.e2_pa / d,
            self.e2_pa / d,
            0.0,
            0.0,
            0.0,
            self.g12_pa,
        )
    }
}

/// Engineering-strain rotation: (ε₁, ε₂, γ₁₂) = T_ε(θ) (ε_x, ε_y, γ_xy), axis 1 at θ from x.
pub fn strain_rotation(theta: f64) -> Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    Matrix3::new(
        c * c,
        s * s,
        c * s,
        s * s,
        c * c,
        -c * s,
        -2.0 * c * s,
        2.0 * c * s,
        c * c - s * s,
    )
}

/// (γ₁z, γ₂z) = R(θ) (γ_xz, γ_yz).
pub fn shear_rotation(theta: f64) -> Matrix2<f64> {
    let (s, c) = theta.sin_cos();
    Matrix2::new(c, s, -s, c)
}

/// A 3×3 stiffness given in axes at θ from x, expressed in x-y: T_εᵀ C T_ε.
pub fn rotate_stiffness(c: &Matrix3<f64>, theta: f64) -> Matrix3<f64> {
    let t = strain_rotation(theta);
    t.transpose() * c * t
}

/// One ply, bottom to top.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ply {
    pub material: OrthotropicMaterial,
    pub thickness_m: f64,
    /// Fibre axis from the laminate's reference axis, about the normal.
    pub angle_deg: f64,
}

/// A ply stack (a single orthotropic material is a one-ply laminate whose thickness the shell
/// gives). Ply thicknesses scale with the shell's thickness: t_ply · h_shell / Σ t_ply.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Laminate {
    pub name: String,
    pub plies: Vec<Ply>,
}

/// A laminate's section constants in its reference axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Abd {
    pub a: Matrix3<f64>,
    pub b: Matrix3<f64>,
    pub d: Matrix3<f64>,
    /// k Σ Q̄s Δz over (γ_xz, γ_yz).
    pub shear: Matrix2<f64>,
    pub thickness_m: f64,
    /// ∫ρ dz, ∫ρ z dz, ∫ρ z² dz.
    pub mass_moments: [f64; 3],
}

impl Laminate {
    pub fn thickness_m(&self) -> f64 {
        self.plies.iter().map(|p| p.thickness_m).sum()
    }

    pub fn validate(&self, key: &str) -> Result<(), FeError> {
        if self.plies.is_empty() {
            return Err(invalid(format!("{key}.plies"), "[]", "give at least one ply"));
        }
        for (i, p) in self.plies.iter().enumerate() {
            let k = format!("{key}.plies[{}]", i + 1);
            if !(p.thickness_m.is_finite() && p.thickness_m > 0.0) {
                return Err(invalid(
                    format!("{k}.thickness_m"),
                    p.thickness_m,
                    "must be finite and > 0",
                ));
            }
            if !p.angle_deg.is_finite() {
                return Err(invalid(format!("{k}.angle_deg"), p.angle_deg, "must be finite"));
            }
            p.material.validate(&format!("{k}.material"))?;
        }
        Ok(())
    }

    /// A, B, D, shear and mass moments at total thickness `h` (plies scaled to it).
    pub fn abd(&self, h: f64, shear_factor: f64) -> Abd {
        let scale = h / self.thickness_m();
        let mut z = -0.5 * h;
        let mut out = Abd {
            a: Matrix3::zeros(),
            b: Matrix3::zeros(),
            d: Matrix3::zeros(),
            shear: Matrix2::zeros(),
            thickness_m: h,
            mass_moments: [0.0; 3],
        };
        for p in &self.plies {
            let (z0, z1) = (z, z + p.thickness_m * scale);
            z = z1;
            let th = p.angle_deg.to_radians();
            let qb = rotate_stiffness(&p.material.q(), th);
            let r = shear_rotation(th);
            let qs = r.transpose() * Matrix2::new(p.material.g13_pa, 0.0, 0.0, p.material.g23_pa) * r;
            let (d1, d2, d3) = (z1 - z0, (z1 * z1 - z0 * z0) / 2.0, (z1.powi(3) - z0.powi(3)) / 3.0);
            out.a += qb * d1;
            out.b += qb * d2;
            out.d += qb * d3;
            out.shear += qs * (shear_factor * d1);
            let rho = p.material.density_kg_m3;
            out.mass_moments[0] += rho * d1;
            out.mass_moments[1] += rho * d2;
            out.mass_moments[2] += rho * d3;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat() -> OrthotropicMaterial {
        OrthotropicMaterial {
            name: "cfrp".into(),
            e1_pa: 140e9,
            e2_pa: 10e9,
            nu12: 0.3,
            g12_pa: 5e9,
            g13_pa: 5e9,
            g23_pa: 3.5e9,
            density_kg_m3: 1600.0,
        }
    }

    #[test]
    fn rotated_q_is_jones_2_98() {
        let q = mat().q();
        let (q11, q12, q22, q66) = (q[(0, 0)], q[(0, 1)], q[(1, 1)], q[(2, 2)]);
        let th = 0.4_f64;
        let (s, c) = th.sin_cos();
        let qb = rotate_stiffness(&q, th);
        let r = [
            (
                0,
                0,
                q11 * c.powi(4) + 2.0 * (q12 + 2.0 * q66) * s * s * c * c + q22 * s.powi(4),
            ),
            (
                0,
                1,
                (q11 + q22 - 4.0 * q66) * s * s * c * c + q12 * (s.powi(4) + c.powi(4)),
            ),
            (
                1,
                1,
                q11 * s.powi(4) + 2.0 * (q12 + 2.0 * q66) * s * s * c * c + q22 * c.powi(4),
            ),
            (
                0,
                2,
                (q11 - q12 - 2.0 * q66) * s * c.powi(3) + (q12 - q22 + 2.0 * q66) * s.powi(3) * c,
            ),
            (
                1,
                2,
                (q11 - q12 - 2.0 * q66) * s.powi(3) * c + (q12 - q22 + 2.0 * q66) * s * c.powi(3),
            ),
            (
                2,
                2,
                (q11 + q22 - 2.0 * q12 - 2.0 * q66) * s * s * c * c + q66 * (s.powi(4) + c.powi(4)),
            ),
        ];
        for (i, j, v) in r {
            assert!(
                (qb[(i, j)] - v).abs() < 1e-12 * q11,
                "Q̄{}{}: {} vs {v}",
                i + 1,
                j + 1,
                qb[(i, j)]
            );
            assert!((qb[(j, i)] - v).abs() < 1e-12 * q11);
        }
    }

    #[test]
    fn bad_materials_name_the_key() {
        let mut m = mat();
        m.nu12 = 4.0;
        let e = m.validate("fe.orthotropic_materials[1]").unwrap_err().to_string();
        assert!(e.starts_with("fe.orthotropic_materials[1].nu12 = 4"), "{e}");
        let mut m = mat();
        m.g23_pa = 0.0;
        let e = m.validate("k").unwrap_err().to_string();
        assert!(e.starts_with("k.g23_pa = 0"), "{e}");
    }
}
