//! Suboptimal H∞ output feedback by γ-iteration (Glover & Doyle 1988; Doyle, Glover, Khargonekar &
//! Francis 1989; general D₁₁ as in Zhou, Doyle & Glover, "Robust and Optimal Control", Ch. 17).
//!
//! 1. Loop shifting (Safonov, Limebeer & Chiang 1989): D₂₂ is removed (y₀ = y − D₂₂u) and put back at
//!    the end, K = K₀(I + D₂₂K₀)⁻¹.
//! 2. Normalisation: u = S_u ũ, ỹ = S_y y with S_u = (D₁₂ᵀD₁₂)^{-1/2}, S_y = (D₂₁D₂₁ᵀ)^{-1/2}, and
//!    orthogonal rotations of z and w so that D₁₂ = [0; I], D₂₁ = [0, I]; K = S_u K̃ S_y.
//! 3. For each γ, with D₁• = [D₁₁ D₁₂], D•₁ = [D₁₁; D₂₁], B = [B₁ B₂], C = [C₁; C₂],
//!    R = D₁•ᵀD₁• − diag(γ²I, 0), R̃ = D•₁D•₁ᵀ − diag(γ²I, 0), γ is achievable iff both Riccati
//!    solutions below exist (stabilising), X ≥ 0, Y ≥ 0 and ρ(XY) < γ².
//! 4. Central controller (Q = 0), with D₁₁ = [D₁₁₁₁ D₁₁₁₂; D₁₁₂₁ D₁₁₂₂] partitioned by (p₁ − m₂, m₂)
//!    rows and (m₁ − p₂, p₂) columns, in the coordinates SLICOT's SB10FD uses (our controller
//!    matched SB10FD's closed-loop norm to all printed digits on a random D₁₁ ≠ 0 plant):
//!
//! ```text
//! X = Ric[A − BR⁻¹D₁•ᵀC₁, −BR⁻¹Bᵀ; −C₁ᵀ(I − D₁•R⁻¹D₁•ᵀ)C₁, ·]
//! Y = Ric[Aᵀ − CᵀR̃⁻¹D•₁B₁ᵀ, −CᵀR̃⁻¹C; −B₁(I − D•₁ᵀR̃⁻¹D•₁)B₁ᵀ, ·]
//! F = −R⁻¹(D₁•ᵀC₁ + BᵀX) = [F₁₁; F₁₂; F₂],  L = −(B₁D•₁ᵀ + YCᵀ)R̃⁻¹ = [L₁₁ L₁₂ L₂],  Z = (I − γ⁻²YX)⁻¹
//! D̂₁₁ = −D₁₁₂₁D₁₁₁₁ᵀ(γ²I − D₁₁₁₁D₁₁₁₁ᵀ)⁻¹D₁₁₁₂ − D₁₁₂₂
//! D̂₁₂D̂₁₂ᵀ = I − D₁₁₂₁(γ²I − D₁₁₁₁ᵀD₁₁₁₁)⁻¹D₁₁₂₁ᵀ,   D̂₂₁ᵀD̂₂₁ = I − D₁₁₁₂ᵀ(γ²I − D₁₁₁₁D₁₁₁₁ᵀ)⁻¹D₁₁₁₂
//! B̂₂ = (B₂ + L₁₂)D̂₁₂,   Ĉ₂ = −D̂₂₁(C₂ + F₁₂)Z,   B̂₁ = −L₂ + B̂₂D̂₁₂⁻¹D̂₁₁
//! Ĉ₁ = F₂Z + D̂₁₁D̂₂₁⁻¹Ĉ₂,   Â = A + LC + B̂₂D̂₁₂⁻¹Ĉ₁,   K = (Â, B̂₁, Ĉ₁, D̂₁₁)
//! ```
//!
//! 5. Certification: a γ that passes step 3 is accepted only if the closed loop with the controller
//!    of step 4 is stable and its norm, proved by the Hamiltonian test (`hinf_norm::level_crossings`),
//!    is ≤ γ(1 + certify_rel_tol). Near the optimum step 3 passes slightly below what the controller
//!    achieves (rounding, not D₁₁: D₁₁ = 0 on the mixed-sensitivity plants), and such γ are rejected.

use super::assumptions::{self, AssumptionError};
use super::bounded;
use super::hinf_norm::{self, NormOptions};
use super::riccati::{self, RiccatiOptions};
use super::ss::StateSpace;
use crate::linalg::{self, EigenError};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HinfOptions {
    /// Bisection stops when γ_hi / γ_lo − 1 ≤ this.
    pub gamma_rel_tol: f64,
    /// Largest γ tried while bracketing; none feasible below it is an error.
    pub gamma_max: f64,
    /// γ-iteration step limit (bracketing plus bisection).
    pub max_iterations: usize,
    /// X ≥ 0 and Y ≥ 0 are accepted down to −psd_tol·max(1, ‖·‖).
    pub psd_tol: f64,
    pub riccati_tol: f64,
    pub riccati_max_iterations: usize,
    /// A γ is accepted only if the built controller's closed loop has ‖T_zw‖∞ ≤ γ(1 + this),
    /// certified by the Hamiltonian test.
    #[serde(default = "default_certify_rel_tol")]
    pub certify_rel_tol: f64,
}

fn default_certify_rel_tol() -> f64 {
    1e-6
}

impl Default for HinfOptions {
    fn default() -> Self {
        HinfOptions {
            gamma_rel_tol: 1e-3,
            gamma_max: 1e6,
            max_iterations: 80,
            psd_tol: 1e-8,
            riccati_tol: 1e-11,
            riccati_max_iterations: 100,
            certify_rel_tol: default_certify_rel_tol(),
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HinfError {
    #[error(transparent)]
    Assumption(#[from] AssumptionError),
    #[error("γ search cannot bracket: no γ ≤ gamma_max = {gamma_max:e} admits a controller (at γ = {gamma_max:e}: {reason}); raise control.gamma_max or relax the weights (lower W_P gain, larger W_U/W_G allowance)")]
    CannotBracket { gamma_max: f64, reason: String },
    #[error("γ-iteration did not converge in {iterations} steps (bracket [{lo:e}, {hi:e}]); raise control.max_iterations or control.gamma_rel_tol")]
    NoConvergence { iterations: usize, lo: f64, hi: f64 },
    #[error("the controller at γ = {gamma:e} does not stabilise the plant (closed-loop pole at Re s = {abscissa:e}); numerical trouble near the optimum, raise control.gamma_rel_tol")]
    Unstable { gamma: f64, abscissa: f64 },
    #[error("bad option {field} = {value}: {reason}")]
    BadOption {
        field: &'static str,
        value: f64,
        reason: &'static str,
    },
    #[error("{0}")]
    Numerical(String),
    #[error("H∞ synthesis: {0}")]
    Eigen(#[from] EigenError),
    #[error("H∞ synthesis: closed-loop norm: {0}")]
    Norm(#[from] hinf_norm::NormError),
}

/// One γ tried, and why it was rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GammaStep {
    pub gamma: f64,
    pub feasible: bool,
    pub reason: String,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HinfSolution {
    pub controller: StateSpace,
    /// The γ of the returned controller: its closed loop is certified below γ(1 + certify_rel_tol).
    pub gamma: f64,
    /// Largest γ the iteration rejected, 0 if none. Not a proof of infeasibility (a γ is also
    /// rejected when rounding spoils its controller); the provable bound is `lower_bound`'s.
    pub gamma_rejected: f64,
    /// Achieved ‖T_zw‖∞ of the closed loop, certified by the Hamiltonian test.
    pub achieved_norm: f64,
    /// Frequency of the peak, rad/s.
    pub peak_rad_s: f64,
    pub steps: Vec<GammaStep>,
    pub closed_loop_abscissa: f64,
}

/// The plant after loop shifting and normalisation, and the maps back.
#[allow(non_snake_case)]
struct Normalised {
    a: DMatrix<f64>,
    b1: DMatrix<f64>,
    b2: DMatrix<f64>,
    c1: DMatrix<f64>,
    c2: DMatrix<f64>,
    d11: DMatrix<f64>,
    d12: DMatrix<f64>,
    d21: DMatrix<f64>,
    /// u = S_u ũ
    s_u: DMatrix<f64>,
    /// ỹ = S_y y
    s_y: DMatrix<f64>,
    /// Original D₂₂ (put back by loop shifting).
    d22: DMatrix<f64>,
}

/// Symmetric inverse square root of a positive definite matrix (None if not positive definite).
fn inv_sqrt(m: &DMatrix<f64>, what: &str) -> Result<Option<DMatrix<f64>>, EigenError> {
    let e = linalg::symmetric_eigen(m.clone(), what)?;
    if e.eigenvalues.iter().any(|v| *v <= 0.0) {
        return Ok(None);
    }
    let d = DMatrix::from_diagonal(&e.eigenvalues.map(|v| 1.0 / v.sqrt()));
    Ok(Some(&e.eigenvectors * d * e.eigenvectors.transpose()))
}

/// Orthonormal basis of the orthogonal complement of the orthonormal columns of `q` (p × r).
fn complement(q: &DMatrix<f64>) -> Result<DMatrix<f64>, EigenError> {
    let p = q.nrows();
    let proj = DMatrix::identity(p, p) - q * q.transpose();
    let e = linalg::symmetric_eigen(proj, "projector onto the complement of D12 or D21ᵀ")?;
    let cols: Vec<_> = (0..p)
        .filter(|&i| e.eigenvalues[i] > 0.5)
        .map(|i| e.eigenvectors.column(i).clone_owned())
        .collect();
    Ok(if cols.is_empty() {
        DMatrix::zeros(p, 0)
    } else {
        DMatrix::from_columns(&cols)
    })
}

fn normalise(p: &StateSpace, n_w: usize, n_z: usize) -> Result<Normalised, HinfError> {
    let n_u = p.n_inputs() - n_w;
    let n_y = p.n_outputs() - n_z;
    let b1 = p.b.columns(0, n_w).clone_owned();
    let b2 = p.b.columns(n_w, n_u).clone_owned();
    let c1 = p.c.rows(0, n_z).clone_owned();
    let c2 = p.c.rows(n_z, n_y).clone_owned();
    let d11 = p.d.view((0, 0), (n_z, n_w)).clone_owned();
    let d12 = p.d.view((0, n_w), (n_z, n_u)).clone_owned();
    let d21 = p.d.view((n_z, 0), (n_y, n_w)).clone_owned();
    let d22 = p.d.view((n_z, n_w), (n_y, n_u)).clone_owned();
    let s_u = inv_sqrt(&(d12.transpose() * &d12), "D12ᵀD12")?
        .ok_or_else(|| HinfError::Numerical("D12ᵀD12 is not positive definite".into()))?;
    let s_y = inv_sqrt(&(&d21 * d21.transpose()), "D21D21ᵀ")?
        .ok_or_else(|| HinfError::Numerical("D21D21ᵀ is not positive definite".into()))?;
    let d12n = &d12 * &s_u;
    let d21n = &s_y * &d21;
    // Θ_z = [D₁₂⊥, D₁₂ S_u] orthogonal: z̃ = Θ_zᵀ z gives D₁₂ = [0; I].
    let theta_z = {
        let perp = complement(&d12n)?;
        let mut t = DMatrix::zeros(n_z, n_z);
        t.view_mut((0, 0), (n_z, n_z - n_u)).copy_from(&perp);
        t.view_mut((0, n_z - n_u), (n_z, n_u)).copy_from(&d12n);
        t
    };
    // Θ_w = [null(D₂₁), (S_y D₂₁)ᵀ] orthogonal: w = Θ_w w̃ gives D₂₁ = [0, I].
    let theta_w = {
        let d21t = d21n.transpose();
        let perp = complement(&d21t)?;
        let mut t = DMatrix::zeros(n_w, n_w);
        t.view_mut((0, 0), (n_w, n_w - n_y)).copy_from(&perp);
        t.view_mut((0, n_w - n_y), (n_w, n_y)).copy_from(&d21t);
        t
    };
    let mut d12_0 = DMatrix::zeros(n_z, n_u);
    d12_0.view_mut((n_z - n_u, 0), (n_u, n_u)).fill_with_identity();
    let mut d21_0 = DMatrix::zeros(n_y, n_w);
    d21_0.view_mut((0, n_w - n_y), (n_y, n_y)).fill_with_identity();
    Ok(Normalised {
        a: p.a.clone(),
        b1: &b1 * &theta_w,
        b2: &b2 * &s_u,
        c1: theta_z.transpose() * &c1,
        c2: &s_y * &c2,
        d11: theta_z.transpose() * &d11 * &theta_w,
        d12: d12_0,
        d21: d21_0,
        s_u,
        s_y,
        d22,
    })
}

/// The X and Y of one feasible γ.
struct Feasible {
    x: DMatrix<f64>,
    y: DMatrix<f64>,
}

fn hstack(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(a.nrows(), a.ncols() + b.ncols());
    m.view_mut((0, 0), a.shape()).copy_from(a);
    m.view_mut((0, a.ncols()), b.shape()).copy_from(b);
    m
}

fn vstack(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    hstack(&a.transpose(), &b.transpose()).transpose()
}

/// Hamiltonian data (F, G, Q) of the X equation for (A, B, C₁, D₁•) with R⁻¹ given.
#[allow(non_snake_case)]
fn x_data(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c1: &DMatrix<f64>,
    d1dot: &DMatrix<f64>,
    r_inv: &DMatrix<f64>,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let b_rinv = b * r_inv;
    let f = a - &b_rinv * d1dot.transpose() * c1;
    let g = &b_rinv * b.transpose();
    let p = c1.nrows();
    let q = c1.transpose() * (DMatrix::identity(p, p) - d1dot * r_inv * d1dot.transpose()) * c1;
    let sym = |m: DMatrix<f64>| (&m + m.transpose()) * 0.5;
    (f, sym(g), sym(q))
}

fn r_matrix(d: &DMatrix<f64>, n_gamma: usize, gamma: f64) -> DMatrix<f64> {
    let mut r = d.transpose() * d;
    for i in 0..n_gamma {
        r[(i, i)] -= gamma * gamma;
    }
    r
}

fn min_max_eig(m: &DMatrix<f64>, what: &str) -> Result<(f64, f64), String> {
    let e = linalg::symmetric_eigenvalues(m, what).map_err(|e| e.to_string())?;
    Ok((e.min(), e.max()))
}

impl Normalised {
    fn d1dot(&self) -> DMatrix<f64> {
        hstack(&self.d11, &self.d12)
    }
    fn ddot1(&self) -> DMatrix<f64> {
        vstack(&self.d11, &self.d21)
    }
    fn b(&self) -> DMatrix<f64> {
        hstack(&self.b1, &self.b2)
    }
    fn c(&self) -> DMatrix<f64> {
        vstack(&self.c1, &self.c2)
    }

    /// γ must exceed max(σ̄[D₁₁₁₁ D₁₁₁₂], σ̄[D₁₁₁₁ᵀ D₁₁₂₁ᵀ]) for R, R̃ to have the right inertia.
    fn d11_bound(&self) -> Result<f64, EigenError> {
        let (p1, m1) = self.d11.shape();
        let (m2, p2) = (self.d12.ncols(), self.d21.nrows());
        let top = self.d11.view((0, 0), (p1 - m2, m1)).clone_owned();
        let left = self.d11.view((0, 0), (p1, m1 - p2)).clone_owned();
        let sv = |m: DMatrix<f64>| -> Result<f64, EigenError> {
            Ok(bounded::singular_values(&m, "D11 block")?
                .iter()
                .copied()
                .fold(0.0, f64::max))
        };
        Ok(sv(top)?.max(sv(left)?))
    }

    fn try_gamma(&self, gamma: f64, opts: &HinfOptions) -> Result<Feasible, String> {
        let ropts = RiccatiOptions {
            tol: opts.riccati_tol,
            max_iterations: opts.riccati_max_iterations,
            ..RiccatiOptions::default()
        };
        let m1 = self.b1.ncols();
        let p1 = self.c1.nrows();
        let inv = |m: DMatrix<f64>, what: &str| m.try_inverse().ok_or_else(|| format!("{what} is singular"));
        let d1dot = self.d1dot();
        let r_inv = inv(r_matrix(&d1dot, m1, gamma), "R")?;
        let (f, g, q) = x_data(&self.a, &self.b(), &self.c1, &d1dot, &r_inv);
        let x = riccati::care(&f, &g, &q, &ropts).map_err(|e| format!("X: {e}"))?.x;
        let (xmin, xmax) = min_max_eig(&x, "X")?;
        if xmin < -opts.psd_tol * xmax.abs().max(1.0) {
            return Err(format!("X is not positive semidefinite (min eigenvalue {xmin:.3e})"));
        }
        let ddot1 = self.ddot1();
        let rt_inv = inv(r_matrix(&ddot1.transpose(), p1, gamma), "R̃")?;
        let (f, g, q) = x_data(
            &self.a.transpose(),
            &self.c().transpose(),
            &self.b1.transpose(),
            &ddot1.transpose(),
            &rt_inv,
        );
        let y = riccati::care(&f, &g, &q, &ropts).map_err(|e| format!("Y: {e}"))?.x;
        let (ymin, ymax) = min_max_eig(&y, "Y")?;
        if ymin < -opts.psd_tol * ymax.abs().max(1.0) {
            return Err(format!("Y is not positive semidefinite (min eigenvalue {ymin:.3e})"));
        }
        // ρ(XY) = λmax(X^{1/2} Y X^{1/2}).
        let ex = linalg::symmetric_eigen(x.clone(), "X").map_err(|e| e.to_string())?;
        let xh = &ex.eigenvectors
            * DMatrix::from_diagonal(&ex.eigenvalues.map(|v| v.max(0.0).sqrt()))
            * ex.eigenvectors.transpose();
        let rho = linalg::symmetric_eigenvalues(&(&xh * &y * &xh), "X^½ Y X^½")
            .map_err(|e| e.to_string())?
            .max();
        if rho.is_nan() || rho >= gamma * gamma {
            return Err(format!("ρ(XY) = {rho:.4e} ≥ γ² = {:.4e}", gamma * gamma));
        }
        Ok(Feasible { x, y })
    }

    /// The central controller of eq. (4) above, in normalised coordinates.
    #[allow(non_snake_case)]
    fn controller(&self, gamma: f64, sol: &Feasible) -> Result<StateSpace, HinfError> {
        let n = self.a.nrows();
        let (p1, m1) = self.d11.shape();
        let (m2, p2) = (self.d12.ncols(), self.d21.nrows());
        let g2 = gamma * gamma;
        let num = |s: &str| HinfError::Numerical(format!("controller formulas at γ = {gamma:e}: {s}"));
        let d1dot = self.d1dot();
        let ddot1 = self.ddot1();
        let r_inv = r_matrix(&d1dot, m1, gamma)
            .try_inverse()
            .ok_or_else(|| num("R singular"))?;
        let rt_inv = r_matrix(&ddot1.transpose(), p1, gamma)
            .try_inverse()
            .ok_or_else(|| num("R̃ singular"))?;
        let (X, Y) = (&sol.x, &sol.y);
        let B = self.b();
        let C = self.c();
        let F = -(&r_inv * (d1dot.transpose() * &self.c1 + B.transpose() * X));
        let L = -((&self.b1 * ddot1.transpose() + Y * C.transpose()) * &rt_inv);
        let F12 = F.rows(m1 - p2, p2).clone_owned();
        let F2 = F.rows(m1, m2).clone_owned();
        let L12 = L.columns(p1 - m2, m2).clone_owned();
        let L2 = L.columns(p1, p2).clone_owned();
        let Z = (DMatrix::identity(n, n) - Y * X / g2)
            .try_inverse()
            .ok_or_else(|| num("I − γ⁻²YX singular"))?;
        let D1111 = self.d11.view((0, 0), (p1 - m2, m1 - p2)).clone_owned();
        let D1112 = self.d11.view((0, m1 - p2), (p1 - m2, p2)).clone_owned();
        let D1121 = self.d11.view((p1 - m2, 0), (m2, m1 - p2)).clone_owned();
        let D1122 = self.d11.view((p1 - m2, m1 - p2), (m2, p2)).clone_owned();
        let a_ = (DMatrix::identity(p1 - m2, p1 - m2) * g2 - &D1111 * D1111.transpose())
            .try_inverse()
            .ok_or_else(|| num("γ²I − D1111D1111ᵀ singular"))?;
        let b_ = (DMatrix::identity(m1 - p2, m1 - p2) * g2 - D1111.transpose() * &D1111)
            .try_inverse()
            .ok_or_else(|| num("γ²I − D1111ᵀD1111 singular"))?;
        let Dh11 = -(&D1121 * D1111.transpose() * &a_ * &D1112) - &D1122;
        let m12 = DMatrix::identity(m2, m2) - &D1121 * &b_ * D1121.transpose();
        let m21 = DMatrix::identity(p2, p2) - D1112.transpose() * &a_ * &D1112;
        let Dh12 = m12.cholesky().ok_or_else(|| num("D̂12 factor not positive"))?.l();
        let Dh21 = m21
            .cholesky()
            .ok_or_else(|| num("D̂21 factor not positive"))?
            .l()
            .transpose();
        let Dh12_inv = Dh12.clone().try_inverse().ok_or_else(|| num("D̂12 singular"))?;
        let Dh21_inv = Dh21.clone().try_inverse().ok_or_else(|| num("D̂21 singular"))?;
        // Dual (observer-side) coordinates of the same central controller, Z on the C side.
        let Bh2 = (&self.b2 + &L12) * &Dh12;
        let Ch2 = -(&Dh21 * (&self.c2 + &F12) * &Z);
        let Bh1 = -&L2 + &Bh2 * &Dh12_inv * &Dh11;
        let Ch1 = &F2 * &Z + &Dh11 * &Dh21_inv * &Ch2;
        let Ah = &self.a + &L * &C + &Bh2 * &Dh12_inv * &Ch1;
        let k = StateSpace {
            a: Ah,
            b: Bh1,
            c: Ch1,
            d: Dh11,
        };
        if k.a.iter().chain(k.b.iter()).chain(k.c.iter()).any(|v| !v.is_finite()) {
            return Err(num("non-finite controller"));
        }
        Ok(k)
    }

    /// Back to the plant's coordinates, then loop shifting: K = K₀(I + D₂₂K₀)⁻¹.
    fn denormalise(&self, k: StateSpace) -> Result<StateSpace, HinfError> {
        let k0 = StateSpace {
            a: k.a,
            b: &k.b * &self.s_y,
            c: &self.s_u * &k.c,
            d: &self.s_u * &k.d * &self.s_y,
        };
        if self.d22.iter().all(|v| *v == 0.0) {
            return Ok(k0);
        }
        let ny = self.d22.nrows();
        let nu = self.d22.ncols();
        let _ = ny;
        let m = (DMatrix::identity(nu, nu) + &k0.d * &self.d22)
            .try_inverse()
            .ok_or_else(|| HinfError::Numerical("I + D_K D22 singular: loop shifting fails".into()))?;
        let a = &k0.a - &k0.b * &self.d22 * &m * &k0.c;
        let b = &k0.b - &k0.b * &self.d22 * &m * &k0.d;
        let c = &m * &k0.c;
        let d = &m * &k0.d;
        Ok(StateSpace { a, b, c, d })
    }

    /// A3/A4: the γ → ∞ Hamiltonians must have no imaginary-axis eigenvalues.
    fn check_axis_zeros(&self) -> Result<(), AssumptionError> {
        let n = self.a.nrows();
        let ham = |f: DMatrix<f64>, g: DMatrix<f64>, q: DMatrix<f64>| {
            let mut h = DMatrix::zeros(2 * n, 2 * n);
            h.view_mut((0, 0), (n, n)).copy_from(&f);
            h.view_mut((0, n), (n, n)).copy_from(&(-g));
            h.view_mut((n, 0), (n, n)).copy_from(&(-q));
            h.view_mut((n, n), (n, n)).copy_from(&(-f.transpose()));
            h
        };
        // Control: F = A − B₂D₁₂ᵀC₁, G = B₂B₂ᵀ, Q = C₁ᵀ(I − D₁₂D₁₂ᵀ)C₁ (D₁₂ orthonormal).
        let p1 = self.c1.nrows();
        let f = &self.a - &self.b2 * self.d12.transpose() * &self.c1;
        let g = &self.b2 * self.b2.transpose();
        let q = self.c1.transpose() * (DMatrix::identity(p1, p1) - &self.d12 * self.d12.transpose()) * &self.c1;
        if let Some(&w) = assumptions::imaginary_axis_eigenvalues(&ham(f, g, q))?.first() {
            return Err(AssumptionError::ImaginaryAxisZero {
                which: "A3",
                matrix: "[A − jωI, B2; C1, D12]",
                omega: w,
                hz: w / (2.0 * std::f64::consts::PI),
                hint:
                    "a mode or weight pole there is invisible in z = [W_P e; W_U u; W_G f], or a weight has a \
                       zero on the imaginary axis; move weight poles/zeros off the axis or give W_G/W_P some gain there"
                        .into(),
            });
        }
        let m1 = self.b1.ncols();
        let f = &self.a - &self.b1 * self.d21.transpose() * &self.c2;
        let g = self.c2.transpose() * &self.c2;
        let q = &self.b1 * (DMatrix::identity(m1, m1) - self.d21.transpose() * &self.d21) * self.b1.transpose();
        if let Some(&w) = assumptions::imaginary_axis_eigenvalues(&ham(f.transpose(), g, q))?.first() {
            return Err(AssumptionError::ImaginaryAxisZero {
                which: "A4",
                matrix: "[A − jωI, B1; C2, D21]",
                omega: w,
                hz: w / (2.0 * std::f64::consts::PI),
                hint: "a plant or weight pole on the imaginary axis that the reference cannot excite; make every \
                       weight strictly stable"
                    .into(),
            });
        }
        Ok(())
    }
}

fn check_options(o: &HinfOptions) -> Result<(), HinfError> {
    let bad = |field, value, reason| Err(HinfError::BadOption { field, value, reason });
    if !(o.gamma_rel_tol.is_finite() && o.gamma_rel_tol > 0.0 && o.gamma_rel_tol < 1.0) {
        return bad("gamma_rel_tol", o.gamma_rel_tol, "must be in (0, 1)");
    }
    if !(o.gamma_max.is_finite() && o.gamma_max > 0.0) {
        return bad("gamma_max", o.gamma_max, "must be finite and > 0");
    }
    if o.max_iterations == 0 {
        return bad("max_iterations", 0.0, "must be >= 1");
    }
    if !(o.riccati_tol.is_finite() && o.riccati_tol > 0.0) {
        return bad("riccati_tol", o.riccati_tol, "must be finite and > 0");
    }
    if !(o.certify_rel_tol.is_finite() && o.certify_rel_tol >= 0.0 && o.certify_rel_tol < 0.1) {
        return bad("certify_rel_tol", o.certify_rel_tol, "must be in [0, 0.1)");
    }
    Ok(())
}

/// The central controller at one fixed γ (no iteration), or why γ is not achievable.
pub fn controller_at_gamma(
    p: &StateSpace,
    n_w: usize,
    n_z: usize,
    gamma: f64,
    opts: &HinfOptions,
) -> Result<StateSpace, HinfError> {
    check_options(opts)?;
    assumptions::check_plant(&p.a, &p.b, &p.c, &p.d, n_w, n_z)?;
    let norm = normalise(p, n_w, n_z)?;
    let sol = norm.try_gamma(gamma, opts).map_err(HinfError::Numerical)?;
    let k = norm.controller(gamma, &sol)?;
    norm.denormalise(k)
}

/// γ-iteration and the central controller for plant `p` with `n_w` disturbances and `n_z`
/// performance outputs (u = K y feeds the remaining inputs from the remaining outputs).
pub fn synthesise(p: &StateSpace, n_w: usize, n_z: usize, opts: &HinfOptions) -> Result<HinfSolution, HinfError> {
    check_options(opts)?;
    assumptions::check_plant(&p.a, &p.b, &p.c, &p.d, n_w, n_z)?;
    let norm = normalise(p, n_w, n_z)?;
    norm.check_axis_zeros()?;
    let mut steps: Vec<GammaStep> = Vec::new();
    let trial = |g: f64, steps: &mut Vec<GammaStep>| -> Result<Result<Accepted, String>, HinfError> {
        let r = accept(&norm, p, n_w, n_z, g, opts)?;
        steps.push(GammaStep {
            gamma: g,
            feasible: r.is_ok(),
            reason: r.as_ref().err().cloned().unwrap_or_default(),
        });
        Ok(r)
    };
    let floor = norm.d11_bound()? * (1.0 + 1e-9);
    // Bracket: an accepted γ_hi by ×4 steps, then a rejected γ_lo by ÷4 steps (floor bounds it).
    let mut g = floor.max(1.0).min(opts.gamma_max);
    let mut best = loop {
        match trial(g, &mut steps)? {
            Ok(a) => break a,
            Err(reason) => {
                if g >= opts.gamma_max || steps.len() >= opts.max_iterations {
                    return Err(HinfError::CannotBracket {
                        gamma_max: opts.gamma_max,
                        reason,
                    });
                }
                g = (g * 4.0).min(opts.gamma_max);
            }
        }
    };
    let mut lo = steps
        .iter()
        .filter(|s| !s.feasible)
        .map(|s| s.gamma)
        .fold(floor, f64::max);
    if steps.len() == 1 {
        let mut g = best.gamma / 4.0;
        loop {
            if g <= floor || g < 1e-12 * best.gamma {
                lo = floor;
                break;
            }
            match trial(g, &mut steps)? {
                Ok(a) => {
                    best = a;
                    g /= 4.0;
                }
                Err(_) => {
                    lo = g;
                    break;
                }
            }
            if steps.len() >= opts.max_iterations {
                return Err(HinfError::NoConvergence {
                    iterations: steps.len(),
                    lo,
                    hi: best.gamma,
                });
            }
        }
    }
    // Bisection (geometric when lo > 0).
    while best.gamma / lo.max(f64::MIN_POSITIVE) - 1.0 > opts.gamma_rel_tol {
        if steps.len() >= opts.max_iterations {
            return Err(HinfError::NoConvergence {
                iterations: steps.len(),
                lo,
                hi: best.gamma,
            });
        }
        let hi = best.gamma;
        let mid = if lo > 0.0 { (lo * hi).sqrt() } else { hi / 2.0 };
        match trial(mid, &mut steps)? {
            Ok(a) => best = a,
            Err(_) => lo = mid,
        }
    }
    Ok(HinfSolution {
        gamma: best.gamma,
        gamma_rejected: if lo > floor { lo } else { 0.0 },
        achieved_norm: best.norm.norm,
        peak_rad_s: best.norm.omega_rad_s,
        steps,
        closed_loop_abscissa: best.abscissa,
        controller: best.controller,
    })
}

/// One γ: the Riccati conditions, then the built controller's closed loop, whose norm the
/// Hamiltonian test certifies. Near the optimum the Riccati conditions pass at γ slightly below
/// what the central controller achieves (D11 = 0 on our plants, so this is not a D11 effect: it
/// is rounding in X, Y and Z = (I − γ⁻²YX)⁻¹ as ρ(XY) → γ², the numerical acceptance SLICOT's
/// SB10AD/SB10FD show too). Such a γ is rejected, so every accepted γ is met by its controller.
fn accept(
    norm: &Normalised,
    p: &StateSpace,
    n_w: usize,
    n_z: usize,
    g: f64,
    opts: &HinfOptions,
) -> Result<Result<Accepted, String>, HinfError> {
    let sol = match norm.try_gamma(g, opts) {
        Ok(s) => s,
        Err(reason) => return Ok(Err(reason)),
    };
    let k = match norm.controller(g, &sol).and_then(|k| norm.denormalise(k)) {
        Ok(k) => k,
        Err(e) => return Ok(Err(e.to_string())),
    };
    let cl = p.lft(&k, n_w, n_z).map_err(HinfError::Numerical)?;
    // A decomposition that fails at one γ rejects that γ (the iteration goes on), it is not fatal.
    let abscissa = match cl.spectral_abscissa() {
        Ok(a) => a,
        Err(e) => return Ok(Err(e.to_string())),
    };
    if abscissa.is_nan() || abscissa >= 0.0 {
        return Ok(Err(format!(
            "the central controller does not stabilise (max Re = {abscissa:.3e})"
        )));
    }
    let nr = match hinf_norm::hinf_norm_certified(&cl, &NormOptions::default(), 1e-9) {
        Ok(nr) => nr,
        Err(e) => return Ok(Err(e.to_string())),
    };
    if nr.norm > g * (1.0 + opts.certify_rel_tol) {
        return Ok(Err(format!(
            "the Riccati conditions pass but the controller achieves {:.6e} > γ (rounding near the optimum)",
            nr.norm
        )));
    }
    Ok(Ok(Accepted {
        gamma: g,
        controller: k,
        norm: nr,
        abscissa,
    }))
}

/// The certified central controller at one γ (no iteration): an error if γ is rejected.
pub fn certified_at_gamma(
    p: &StateSpace,
    n_w: usize,
    n_z: usize,
    gamma: f64,
    opts: &HinfOptions,
) -> Result<HinfSolution, HinfError> {
    check_options(opts)?;
    assumptions::check_plant(&p.a, &p.b, &p.c, &p.d, n_w, n_z)?;
    let norm = normalise(p, n_w, n_z)?;
    match accept(&norm, p, n_w, n_z, gamma, opts)? {
        Ok(a) => Ok(HinfSolution {
            gamma,
            gamma_rejected: 0.0,
            achieved_norm: a.norm.norm,
            peak_rad_s: a.norm.omega_rad_s,
            steps: vec![GammaStep {
                gamma,
                feasible: true,
                reason: String::new(),
            }],
            closed_loop_abscissa: a.abscissa,
            controller: a.controller,
        }),
        Err(reason) => Err(HinfError::Numerical(format!(
            "γ = {gamma:e} is not achievable: {reason}"
        ))),
    }
}

/// An accepted γ and what its controller achieves.
struct Accepted {
    gamma: f64,
    controller: StateSpace,
    norm: hinf_norm::NormResult,
    abscissa: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Scalar mixed sensitivity on G = 1/(s+1): the achieved norm must be ≤ γ and close to it.
    #[test]
    fn first_order_mixed_sensitivity_meets_its_gamma() {
        let g = StateSpace {
            a: DMatrix::from_element(1, 1, -1.0),
            b: DMatrix::from_element(1, 1, 1.0),
            c: DMatrix::from_element(1, 1, 1.0),
            d: DMatrix::zeros(1, 1),
        };
        let wp = super::super::weights::transfer_function(&[0.5, 1.0], &[1.0, 0.01]).unwrap();
        let wu = StateSpace::gain(DMatrix::from_element(1, 1, 0.1));
        let wg = StateSpace::gain(DMatrix::from_element(1, 1, 0.1));
        let aug = super::super::augmented_plant::build(&g, &wp, &wu, &wg).unwrap();
        let sol = synthesise(&aug.p, aug.n_w, aug.n_z, &HinfOptions::default()).unwrap();
        assert!(sol.closed_loop_abscissa < 0.0);
        assert!(
            sol.achieved_norm <= sol.gamma * (1.0 + 1e-6),
            "{} > {}",
            sol.achieved_norm,
            sol.gamma
        );
        assert!(sol.gamma <= sol.gamma_rejected * 1.01 + 1e-9);
        // D11 ≠ 0 here (W_P has a feedthrough 0.5), so the general formulas are exercised.
        assert!(aug.p.d[(0, 0)].abs() > 0.1);
    }

    /// Random stable plants with D11 ≠ 0, D22 ≠ 0 and non-orthogonal D12, D21.
    #[test]
    fn general_plants_meet_gamma_after_loop_shifting() {
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _case in 0..5 {
            let (n, nw, nu, nz, ny) = (4, 3, 2, 3, 2);
            let mut a = DMatrix::from_fn(n, n, |_, _| rnd());
            let shift = a
                .complex_eigenvalues()
                .iter()
                .map(|z| z.re)
                .fold(f64::NEG_INFINITY, f64::max)
                + 0.5;
            for i in 0..n {
                a[(i, i)] -= shift;
            }
            let b = DMatrix::from_fn(n, nw + nu, |_, _| rnd());
            let c = DMatrix::from_fn(nz + ny, n, |_, _| rnd());
            let mut d = DMatrix::from_fn(nz + ny, nw + nu, |_, _| 0.3 * rnd());
            for i in 0..nu {
                d[(nz - nu + i, nw + i)] += 1.0; // D12 full column rank
            }
            for i in 0..ny {
                d[(nz + i, nw - ny + i)] += 1.0; // D21 full row rank
            }
            let p = StateSpace { a, b, c, d };
            let sol = synthesise(&p, nw, nz, &HinfOptions::default()).unwrap();
            assert!(sol.closed_loop_abscissa < 0.0);
            // No fixed-γ central controller on a fine grid does better than ours by more than 0.2 %.
            let mut best = f64::INFINITY;
            for i in 0..60 {
                let g = sol.gamma_rejected * 0.9 * 1.02f64.powi(i);
                if let Ok(k) = controller_at_gamma(&p, nw, nz, g, &HinfOptions::default()) {
                    let cl = p.lft(&k, nw, nz).unwrap();
                    if cl.spectral_abscissa().unwrap() < 0.0 {
                        best = best.min(hinf_norm::hinf_norm(&cl, &NormOptions::default()).unwrap().norm);
                    }
                }
            }
            assert!(
                sol.achieved_norm <= best * 1.002,
                "achieved {} vs best on a γ grid {best}",
                sol.achieved_norm
            );
            // Every accepted γ is certified: the closed loop is below it.
            assert!(
                sol.achieved_norm <= sol.gamma * (1.0 + 1e-6),
                "achieved {} above the accepted γ {}",
                sol.achieved_norm,
                sol.gamma
            );
        }
    }

    #[test]
    fn nan_in_the_plant_or_a_weight_is_a_typed_error_not_a_hang() {
        let g = StateSpace {
            a: DMatrix::from_row_slice(2, 2, &[-1.0, 3.0, -3.0, -0.2]),
            b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            c: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            d: DMatrix::zeros(1, 1),
        };
        let wp = super::super::weights::transfer_function(&[0.5, 1.0], &[1.0, 0.01]).unwrap();
        let c = |v: f64| StateSpace::gain(DMatrix::from_element(1, 1, v));
        let mut bad_g = g.clone();
        bad_g.a[(1, 0)] = f64::NAN;
        let aug = super::super::augmented_plant::build(&bad_g, &wp, &c(0.1), &c(0.1)).unwrap();
        let e = synthesise(&aug.p, aug.n_w, aug.n_z, &HinfOptions::default()).unwrap_err();
        assert!(
            matches!(e, HinfError::Assumption(AssumptionError::NotFinite { matrix: "A", .. })),
            "{e}"
        );
        let mut bad_w = wp.clone();
        bad_w.c[(0, 0)] = f64::NAN;
        let aug = super::super::augmented_plant::build(&g, &bad_w, &c(0.1), &c(0.1)).unwrap();
        let e = synthesise(&aug.p, aug.n_w, aug.n_z, &HinfOptions::default()).unwrap_err();
        assert!(
            matches!(e, HinfError::Assumption(AssumptionError::NotFinite { .. })),
            "{e}"
        );
        assert!(e.to_string().contains("not finite"), "{e}");
        // And the bounded helpers themselves: a NaN state matrix is an error, not a spin.
        assert!(bad_g.spectral_abscissa().is_err());
    }

    #[test]
    fn plant_with_an_unreachable_undamped_mode_is_not_stabilisable() {
        // G: a coil (1/(s+1)) plus an undamped 5 Hz mode that no voltage reaches but the force sees.
        let w = 2.0 * std::f64::consts::PI * 5.0;
        let g = StateSpace {
            a: DMatrix::from_row_slice(3, 3, &[-1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -w * w, 0.0]),
            b: DMatrix::from_row_slice(3, 1, &[1.0, 0.0, 0.0]),
            c: DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 0.0]),
            d: DMatrix::zeros(1, 1),
        };
        let wp = super::super::weights::WeightSpec::paper_performance()
            .realise()
            .unwrap();
        let wu = StateSpace::gain(DMatrix::from_element(1, 1, 0.05));
        let wg = StateSpace::gain(DMatrix::from_element(1, 1, 0.1));
        let aug = super::super::augmented_plant::build(&g, &wp, &wu, &wg).unwrap();
        let e = synthesise(&aug.p, aug.n_w, aug.n_z, &HinfOptions::default()).unwrap_err();
        let msg = e.to_string();
        assert!(
            matches!(e, HinfError::Assumption(AssumptionError::NotStabilisable { .. })),
            "{msg}"
        );
        assert!(
            msg.contains("A1") && msg.contains("5.0000 Hz") && msg.contains("damping"),
            "{msg}"
        );
    }
}
