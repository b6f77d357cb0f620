//! Rayleigh-Ritz modes of a thin (Kirchhoff) cantilever plate of trapezoidal planform.
//!
//! This stands in for a real FE model: it produces the shipped example modal models
//! (`examples/gen_modal_models.rs`) in the `dwt-modal-model/1` format.
//!
//! Geometry: x streamwise (aft), y spanwise, z up. The root edge y = 0 runs from the root
//! leading edge x = 0 to x = `root_chord_m`; the tip edge y = `span_m` from
//! x = `tip_le_offset_m` to x = `tip_le_offset_m + tip_chord_m`. The root is clamped
//! (w = 0, ∂w/∂y = 0), the other three edges are free.
//!
//! Method: mapped coordinates ξ (chord fraction) and η (span fraction),
//! `x = x_le(η) + ξ c(η)`, `y = η s`, with `x_le(η) = η · tip_le_offset`,
//! `c(η) = c_r + η (c_t − c_r)`. Trial functions `w = η² P̂_i(ξ) P̂_j(η)` with P̂ the
//! orthonormal shifted Legendre polynomials on [0, 1] (the η² factor satisfies the clamp).
//! Strain energy `½ D ∫ [(w_xx + w_yy)² − 2(1−ν)(w_xx w_yy − w_xy²)] dA` and kinetic energy
//! `½ ω² ρh ∫ w² dA` are integrated by Gauss-Legendre quadrature in (ξ, η) with the exact
//! Jacobian of the (bilinear) map; physical second derivatives include the map's own second
//! derivative (x_ξη = c_t − c_r), so tapered plates are handled exactly up to quadrature.
//! `K a = ω² M a` is solved by a Cholesky factor of M and a symmetric eigen solve.

use nalgebra::{DMatrix, SymmetricEigen};
use serde::{Deserialize, Serialize};

use crate::structure::modal_model::{Component, ModalModel, ModalModelError, Mode, Node, MODAL_MODEL_FORMAT};

/// Errors of the plate solver; `Invalid` names the offending field and its value.
#[derive(Debug, thiserror::Error)]
pub enum RitzPlateError {
    #[error("ritz plate: {field} = {value}: {reason}")]
    Invalid {
        field: String,
        value: String,
        reason: String,
    },
    #[error("ritz plate: mass matrix is not positive definite for basis {chord_degree} x {span_degree} (ill-conditioned basis; lower the degrees)")]
    MassNotPositiveDefinite { chord_degree: usize, span_degree: usize },
    #[error("ritz plate: symmetric eigen solver did not converge ({n} unknowns)")]
    EigenSolverFailed { n: usize },
    #[error("ritz plate: mode {mode} vanishes at every node (nodes too coarse for the mode)")]
    ModeVanishesAtNodes { mode: usize },
    #[error(transparent)]
    ModalModel(#[from] ModalModelError),
}

fn invalid(field: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> RitzPlateError {
    RitzPlateError::Invalid {
        field: field.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// Thin isotropic trapezoidal plate, clamped along its root edge y = 0, free elsewhere.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrapezoidPlate {
    /// Chord of the clamped root edge (y = 0), leading edge at x = 0.
    pub root_chord_m: f64,
    /// Chord of the free tip edge (y = span).
    pub tip_chord_m: f64,
    /// Distance from the root edge to the tip edge (along y).
    pub span_m: f64,
    /// x of the tip leading edge relative to the root leading edge (sweep; may be negative).
    pub tip_le_offset_m: f64,
    pub thickness_m: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    pub density_kg_m3: f64,
}

/// Polynomial orders and quadrature of the Ritz basis.
///
/// The basis holds `(chord_degree + 1) · (span_degree + 1)` functions; the spaces are nested
/// (a higher degree contains the lower one), so with the same quadrature rule every
/// frequency can only decrease as a degree grows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RitzBasis {
    /// Highest Legendre degree along the chord (ξ).
    pub chord_degree: usize,
    /// Highest Legendre degree along the span (η), multiplied by η².
    pub span_degree: usize,
    /// Gauss points along the chord.
    pub chord_points: usize,
    /// Gauss points along the span.
    pub span_points: usize,
}

impl RitzBasis {
    /// Highest degree accepted in either direction.
    pub const MAX_DEGREE: usize = 30;
    /// Most Gauss points accepted in either direction.
    pub const MAX_POINTS: usize = 80;

    /// Basis of the given degrees with a quadrature that is exact in ξ for any trapezoid
    /// (the integrands are polynomial in ξ of degree ≤ 2·chord_degree) and exact in η for
    /// parallelograms; for tapered plates the η integrands are rational, hence the margin.
    pub fn new(chord_degree: usize, span_degree: usize) -> Self {
        RitzBasis {
            chord_degree,
            span_degree,
            chord_points: chord_degree + 3,
            span_points: span_degree + 12,
        }
    }

    pub fn n_functions(&self) -> usize {
        (self.chord_degree + 1) * (self.span_degree + 1)
    }

    pub fn validate(&self) -> Result<(), RitzPlateError> {
        if self.chord_degree > Self::MAX_DEGREE {
            return Err(invalid(
                "basis.chord_degree",
                self.chord_degree,
                format!("must be <= {}", Self::MAX_DEGREE),
            ));
        }
        if self.span_degree > Self::MAX_DEGREE {
            return Err(invalid(
                "basis.span_degree",
                self.span_degree,
                format!("must be <= {}", Self::MAX_DEGREE),
            ));
        }
        // Mass integrand is degree 2·p in ξ and 2·q + 4 in η: fewer points make M singular.
        let min_chord = self.chord_degree + 1;
        let min_span = self.span_degree + 3;
        if self.chord_points < min_chord || self.chord_points > Self::MAX_POINTS {
            return Err(invalid(
                "basis.chord_points",
                self.chord_points,
                format!(
                    "must be in {min_chord}..={} (chord_degree + 1 at least)",
                    Self::MAX_POINTS
                ),
            ));
        }
        if self.span_points < min_span || self.span_points > Self::MAX_POINTS {
            return Err(invalid(
                "basis.span_points",
                self.span_points,
                format!(
                    "must be in {min_span}..={} (span_degree + 3 at least)",
                    Self::MAX_POINTS
                ),
            ));
        }
        Ok(())
    }
}

impl Default for RitzBasis {
    /// Degree 9 chordwise, 11 spanwise (120 functions): the first 12 modes of the shipped
    /// plates converge to better than 0.1 %.
    fn default() -> Self {
        RitzBasis::new(9, 11)
    }
}

/// Modes of a plate from `TrapezoidPlate::solve`, ascending in frequency.
#[derive(Debug, Clone)]
pub struct RitzModes {
    pub plate: TrapezoidPlate,
    pub basis: RitzBasis,
    /// Circular natural frequencies ω (rad/s), ascending.
    pub omega_rad_s: Vec<f64>,
    /// Column r holds the Ritz coefficients of mode r, mass-normalised: aᵀ M a = 1 kg.
    pub coefficients: DMatrix<f64>,
}

/// Deflection and slopes at a point, per unit of modal coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deflection {
    pub w: f64,
    pub w_x: f64,
    pub w_y: f64,
}

/// Physical derivatives of one function at one point.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct PhysicalDerivatives {
    w: f64,
    w_x: f64,
    w_y: f64,
    w_xx: f64,
    w_yy: f64,
    w_xy: f64,
}

/// Derivatives in the mapped coordinates (ξ, η).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct ReferenceDerivatives {
    w: f64,
    w_xi: f64,
    w_eta: f64,
    w_xixi: f64,
    w_xieta: f64,
    w_etaeta: f64,
}

/// The map (ξ, η) ↦ (x, y) at one point: J = ∂(x, y)/∂(ξ, η), its inverse and det.
#[derive(Debug, Clone, Copy)]
struct MapPoint {
    /// J⁻¹ = ∂(ξ, η)/∂(x, y): [[ξ_x, ξ_y], [η_x, η_y]].
    inv: [[f64; 2]; 2],
    /// x_ξη, the only non-zero second derivative of the map (y is linear in η).
    x_xieta: f64,
    det: f64,
}

impl PhysicalDerivatives {
    /// Chain rule: ∇w = J⁻ᵀ ∇_ref w and H = J⁻ᵀ (H_ref − w_x ∇²_ref x − w_y ∇²_ref y) J⁻¹.
    fn from_reference(r: &ReferenceDerivatives, m: &MapPoint) -> Self {
        let g = &m.inv;
        // w_x = W_ξ ξ_x + W_η η_x, w_y = W_ξ ξ_y + W_η η_y
        let w_x = r.w_xi * g[0][0] + r.w_eta * g[1][0];
        let w_y = r.w_xi * g[0][1] + r.w_eta * g[1][1];
        // Corrected reference Hessian (∇²y = 0, ∇²x has only the ξη entry).
        let h_xixi = r.w_xixi;
        let h_xieta = r.w_xieta - w_x * m.x_xieta;
        let h_etaeta = r.w_etaeta;
        // H_ab = Σ_cd G_ca H'_cd G_db with G = J⁻¹ (rows ξ, η; columns x, y).
        let hess = |a: usize, b: usize| -> f64 {
            h_xixi * g[0][a] * g[0][b]
                + h_xieta * (g[0][a] * g[1][b] + g[1][a] * g[0][b])
                + h_etaeta * g[1][a] * g[1][b]
        };
        PhysicalDerivatives {
            w: r.w,
            w_x,
            w_y,
            w_xx: hess(0, 0),
            w_yy: hess(1, 1),
            w_xy: hess(0, 1),
        }
    }
}

/// Gauss-Legendre nodes and weights on [0, 1] (Newton on the Legendre recurrence).
fn gauss_legendre_01(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = Vec::with_capacity(n);
    let mut weights = Vec::with_capacity(n);
    let nf = n as f64;
    for i in 0..n {
        // Tricomi's initial guess for root i (descending in s).
        let mut s = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre_with_derivative(n, s);
            dp = d;
            let ds = p / d;
            s -= ds;
            if ds.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre_with_derivative(n, s);
        if d.is_finite() {
            dp = d;
        }
        let w = 2.0 / ((1.0 - s * s) * dp * dp);
        nodes.push(0.5 * (1.0 + s));
        weights.push(0.5 * w);
    }
    (nodes, weights)
}

/// P_n(s) and P_n'(s) on [−1, 1].
fn legendre_with_derivative(n: usize, s: f64) -> (f64, f64) {
    let mut p0 = 1.0;
    let mut p1 = s;
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 1..n {
        let kf = k as f64;
        let p2 = ((2.0 * kf + 1.0) * s * p1 - kf * p0) / (kf + 1.0);
        p0 = p1;
        p1 = p2;
    }
    let nf = n as f64;
    let d = nf * (s * p1 - p0) / (s * s - 1.0);
    (p1, d)
}

/// Orthonormal shifted Legendre polynomials on [0, 1], P̂_n(t) = √(2n+1) P_n(2t − 1),
/// with first and second derivatives in t, for n = 0..=degree.
fn shifted_legendre(degree: usize, t: f64) -> Vec<[f64; 3]> {
    let s = 2.0 * t - 1.0;
    let mut out: Vec<[f64; 3]> = Vec::with_capacity(degree + 1);
    // Raw P_n, P_n', P_n'' in s by the differentiated three-term recurrence.
    let mut raw: Vec<[f64; 3]> = Vec::with_capacity(degree + 1);
    raw.push([1.0, 0.0, 0.0]);
    if degree >= 1 {
        raw.push([s, 1.0, 0.0]);
    }
    for n in 1..degree {
        let nf = n as f64;
        let a = (2.0 * nf + 1.0) / (nf + 1.0);
        let c = nf / (nf + 1.0);
        let [p, dp, ddp] = raw[n];
        let [q, dq, ddq] = raw[n - 1];
        raw.push([
            a * s * p - c * q,
            a * (p + s * dp) - c * dq,
            a * (2.0 * dp + s * ddp) - c * ddq,
        ]);
    }
    for (n, [p, dp, ddp]) in raw.into_iter().enumerate() {
        let scale = (2.0 * n as f64 + 1.0).sqrt();
        out.push([scale * p, scale * 2.0 * dp, scale * 4.0 * ddp]);
    }
    out
}

/// Spanwise functions η² P̂_j(η) with first and second derivatives.
fn span_functions(degree: usize, eta: f64) -> Vec<[f64; 3]> {
    shifted_legendre(degree, eta)
        .into_iter()
        .map(|[p, dp, ddp]| {
            [
                eta * eta * p,
                2.0 * eta * p + eta * eta * dp,
                2.0 * p + 4.0 * eta * dp + eta * eta * ddp,
            ]
        })
        .collect()
}

impl TrapezoidPlate {
    /// Check every field; the error names the field and its value.
    pub fn validate(&self) -> Result<(), RitzPlateError> {
        let positive = [
            ("root_chord_m", self.root_chord_m),
            ("tip_chord_m", self.tip_chord_m),
            ("span_m", self.span_m),
            ("thickness_m", self.thickness_m),
            ("youngs_modulus_pa", self.youngs_modulus_pa),
            ("density_kg_m3", self.density_kg_m3),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(name, v, "must be finite and > 0"));
            }
        }
        if !self.tip_le_offset_m.is_finite() {
            return Err(invalid("tip_le_offset_m", self.tip_le_offset_m, "must be finite"));
        }
        let nu = self.poisson_ratio;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(invalid("poisson_ratio", nu, "must be in (-1, 0.5)"));
        }
        let smallest = self.root_chord_m.min(self.tip_chord_m).min(self.span_m);
        if self.thickness_m >= smallest {
            return Err(invalid(
                "thickness_m",
                self.thickness_m,
                format!("a thin plate must be thinner than its smallest dimension ({smallest} m)"),
            ));
        }
        Ok(())
    }

    /// D = E h³ / (12 (1 − ν²)).
    pub fn flexural_rigidity(&self) -> f64 {
        self.youngs_modulus_pa * self.thickness_m.powi(3) / (12.0 * (1.0 - self.poisson_ratio.powi(2)))
    }

    /// Mass per unit area ρh.
    pub fn areal_density(&self) -> f64 {
        self.density_kg_m3 * self.thickness_m
    }

    /// Exact planform area (c_r + c_t) s / 2.
    pub fn area_m2(&self) -> f64 {
        0.5 * (self.root_chord_m + self.tip_chord_m) * self.span_m
    }

    /// Total mass ρ h · area.
    pub fn mass_kg(&self) -> f64 {
        self.areal_density() * self.area_m2()
    }

    /// Physical point of the mapped coordinates (ξ, η) ∈ [0, 1]².
    pub fn point(&self, xi: f64, eta: f64) -> (f64, f64) {
        let c = self.chord_at(eta);
        (eta * self.tip_le_offset_m + xi * c, eta * self.span_m)
    }

    /// Mapped coordinates (ξ, η) of a physical point (ξ, η outside [0, 1] when off the plate).
    pub fn mapped(&self, x: f64, y: f64) -> (f64, f64) {
        let eta = y / self.span_m;
        let xi = (x - eta * self.tip_le_offset_m) / self.chord_at(eta);
        (xi, eta)
    }

    fn chord_at(&self, eta: f64) -> f64 {
        self.root_chord_m + eta * (self.tip_chord_m - self.root_chord_m)
    }

    fn map_at(&self, xi: f64, eta: f64) -> MapPoint {
        let dc = self.tip_chord_m - self.root_chord_m;
        let c = self.chord_at(eta);
        let x_xi = c;
        let x_eta = self.tip_le_offset_m + xi * dc;
        let y_eta = self.span_m;
        // J = [[x_ξ, x_η], [0, y_η]]
        let det = x_xi * y_eta;
        let inv = [[1.0 / x_xi, -x_eta / det], [0.0, 1.0 / y_eta]];
        MapPoint { inv, x_xieta: dc, det }
    }

    /// ρh ∫ w(x, y)² dA by the solver's own quadrature (for w = 1 this is the plate's mass).
    pub fn generalised_mass(&self, basis: &RitzBasis, w: impl Fn(f64, f64) -> f64) -> Result<f64, RitzPlateError> {
        self.validate()?;
        basis.validate()?;
        let (xn, xw) = gauss_legendre_01(basis.chord_points);
        let (en, ew) = gauss_legendre_01(basis.span_points);
        let mut sum = 0.0;
        for (&eta, &we) in en.iter().zip(&ew) {
            for (&xi, &wx) in xn.iter().zip(&xw) {
                let (x, y) = self.point(xi, eta);
                let v = w(x, y);
                sum += wx * we * self.map_at(xi, eta).det * v * v;
            }
        }
        Ok(self.areal_density() * sum)
    }

    /// Stiffness K and mass M of the Ritz basis (symmetric, n × n, DOF k = i + (p + 1) j
    /// for chordwise degree i and spanwise degree j).
    pub fn assemble(&self, basis: &RitzBasis) -> Result<(DMatrix<f64>, DMatrix<f64>), RitzPlateError> {
        self.validate()?;
        basis.validate()?;
        let n = basis.n_functions();
        let nc = basis.chord_degree + 1;
        let d = self.flexural_rigidity();
        let rho_h = self.areal_density();
        let nu = self.poisson_ratio;
        let (xn, xw) = gauss_legendre_01(basis.chord_points);
        let (en, ew) = gauss_legendre_01(basis.span_points);
        let chord_tables: Vec<Vec<[f64; 3]>> = xn.iter().map(|&xi| shifted_legendre(basis.chord_degree, xi)).collect();

        // Rows of B hold the curvatures κ = [w_xx, w_yy, 2 w_xy] of every function at every
        // point, rows of CB the weighted moments w D C κ with
        // C = [[1, ν, 0], [ν, 1, 0], [0, 0, (1 − ν)/2]]: K = Bᵀ CB, M = Nᵀ WN (one product each).
        let n_points = basis.chord_points * basis.span_points;
        let mut b = DMatrix::<f64>::zeros(3 * n_points, n);
        let mut cb = DMatrix::<f64>::zeros(3 * n_points, n);
        let mut shape = DMatrix::<f64>::zeros(n_points, n);
        let mut weighted_shape = DMatrix::<f64>::zeros(n_points, n);
        let mut point = 0;
        for (&eta, &we) in en.iter().zip(&ew) {
            let span_table = span_functions(basis.span_degree, eta);
            for ((&xi, &wx), chord_table) in xn.iter().zip(&xw).zip(&chord_tables) {
                let map = self.map_at(xi, eta);
                let weight = wx * we * map.det;
                let (wk, wm) = (weight * d, weight * rho_h);
                let row = 3 * point;
                for (j, g) in span_table.iter().enumerate() {
                    for (i, f) in chord_table.iter().enumerate() {
                        let r = ReferenceDerivatives {
                            w: f[0] * g[0],
                            w_xi: f[1] * g[0],
                            w_eta: f[0] * g[1],
                            w_xixi: f[2] * g[0],
                            w_xieta: f[1] * g[1],
                            w_etaeta: f[0] * g[2],
                        };
                        let p = PhysicalDerivatives::from_reference(&r, &map);
                        let col = i + nc * j;
                        shape[(point, col)] = p.w;
                        weighted_shape[(point, col)] = wm * p.w;
                        b[(row, col)] = p.w_xx;
                        b[(row + 1, col)] = p.w_yy;
                        b[(row + 2, col)] = 2.0 * p.w_xy;
                        cb[(row, col)] = wk * (p.w_xx + nu * p.w_yy);
                        cb[(row + 1, col)] = wk * (nu * p.w_xx + p.w_yy);
                        cb[(row + 2, col)] = wk * (1.0 - nu) * p.w_xy;
                    }
                }
                point += 1;
            }
        }
        let k = b.transpose() * cb;
        let m = shape.transpose() * weighted_shape;
        // Remove round-off asymmetry.
        let k = (&k + k.transpose()) * 0.5;
        let m = (&m + m.transpose()) * 0.5;
        Ok((k, m))
    }

    /// Natural modes in the given basis, ascending, mass-normalised.
    pub fn solve(&self, basis: &RitzBasis) -> Result<RitzModes, RitzPlateError> {
        let (k, m) = self.assemble(basis)?;
        let n = k.nrows();
        let not_pd = || RitzPlateError::MassNotPositiveDefinite {
            chord_degree: basis.chord_degree,
            span_degree: basis.span_degree,
        };
        let l = m.cholesky().ok_or_else(not_pd)?.l();
        // A = L⁻¹ K L⁻ᵀ = L⁻¹ (L⁻¹ K)ᵀ since K is symmetric.
        let x = l.solve_lower_triangular(&k).ok_or_else(not_pd)?;
        let a = l.solve_lower_triangular(&x.transpose()).ok_or_else(not_pd)?;
        let a = (&a + a.transpose()) * 0.5;
        let eig = SymmetricEigen::try_new(a, f64::EPSILON, 10_000 * n.max(1))
            .ok_or(RitzPlateError::EigenSolverFailed { n })?;
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&p, &q| eig.eigenvalues[p].total_cmp(&eig.eigenvalues[q]));
        let mut omega = Vec::with_capacity(n);
        let mut coefficients = DMatrix::<f64>::zeros(n, n);
        for (col, &r) in order.iter().enumerate() {
            let lam = eig.eigenvalues[r];
            if !lam.is_finite() {
                return Err(RitzPlateError::EigenSolverFailed { n });
            }
            // K is positive definite for a clamped plate; tiny negatives are round-off.
            omega.push(lam.max(0.0).sqrt());
            let y = eig.eigenvectors.column(r).into_owned();
            let coeff = l
                .tr_solve_lower_triangular(&y)
                .ok_or(RitzPlateError::EigenSolverFailed { n })?;
            coefficients.set_column(col, &coeff);
        }
        Ok(RitzModes {
            plate: *self,
            basis: *basis,
            omega_rad_s: omega,
            coefficients,
        })
    }

    /// Modal model of the first `n_modes` modes (default basis) on a
    /// `nodes_chordwise × nodes_spanwise` grid in mapped coordinates (equal chord and span
    /// fractions, leading edge to trailing edge, root to tip, both edges included).
    ///
    /// Node id = 1 + i + nodes_chordwise · j (i chordwise, j spanwise, both from 0), z = 0.
    /// Components [tz, rx, ry] with rx = ∂w/∂y and ry = −∂w/∂x (right-hand rule, z up).
    /// Each shape is scaled so that max |tz| over the nodes is 1 with that entry positive;
    /// modal_mass_kg = ρh ∫ w² dA of the scaled shape. Every mode gets `damping_ratio`.
    pub fn modal_model(
        &self,
        name: &str,
        n_modes: usize,
        nodes_chordwise: usize,
        nodes_spanwise: usize,
        damping_ratio: f64,
    ) -> Result<ModalModel, RitzPlateError> {
        self.modal_model_with_basis(
            name,
            n_modes,
            nodes_chordwise,
            nodes_spanwise,
            damping_ratio,
            &RitzBasis::default(),
        )
    }

    /// As `modal_model`, with an explicit Ritz basis.
    pub fn modal_model_with_basis(
        &self,
        name: &str,
        n_modes: usize,
        nodes_chordwise: usize,
        nodes_spanwise: usize,
        damping_ratio: f64,
        basis: &RitzBasis,
    ) -> Result<ModalModel, RitzPlateError> {
        self.validate()?;
        basis.validate()?;
        if n_modes == 0 || n_modes > basis.n_functions() {
            return Err(invalid(
                "n_modes",
                n_modes,
                format!("must be in 1..={} (the basis size)", basis.n_functions()),
            ));
        }
        const MAX_NODES: usize = 10_000;
        if !(2..=MAX_NODES).contains(&nodes_chordwise) {
            return Err(invalid(
                "nodes_chordwise",
                nodes_chordwise,
                format!("must be in 2..={MAX_NODES}"),
            ));
        }
        if !(2..=MAX_NODES).contains(&nodes_spanwise) {
            return Err(invalid(
                "nodes_spanwise",
                nodes_spanwise,
                format!("must be in 2..={MAX_NODES}"),
            ));
        }
        if nodes_chordwise * nodes_spanwise > MAX_NODES {
            return Err(invalid(
                "nodes_chordwise * nodes_spanwise",
                nodes_chordwise * nodes_spanwise,
                format!("must be <= {MAX_NODES}"),
            ));
        }
        if !(damping_ratio.is_finite() && (0.0..1.0).contains(&damping_ratio)) {
            return Err(invalid("damping_ratio", damping_ratio, "must be in [0, 1)"));
        }
        let modes = self.solve(basis)?;

        let mut nodes = Vec::with_capacity(nodes_chordwise * nodes_spanwise);
        let mut grid = Vec::with_capacity(nodes_chordwise * nodes_spanwise);
        for j in 0..nodes_spanwise {
            let eta = j as f64 / (nodes_spanwise - 1) as f64;
            for i in 0..nodes_chordwise {
                let xi = i as f64 / (nodes_chordwise - 1) as f64;
                let (x, y) = self.point(xi, eta);
                nodes.push(Node {
                    id: (1 + i + nodes_chordwise * j) as u32,
                    x_m: x,
                    y_m: y,
                    z_m: 0.0,
                });
                grid.push((xi, eta));
            }
        }

        let mut out_modes = Vec::with_capacity(n_modes);
        for r in 0..n_modes {
            let raw: Vec<Deflection> = grid
                .iter()
                .map(|&(xi, eta)| modes.deflection_mapped(r, xi, eta))
                .collect();
            let mut peak = 0.0_f64;
            let mut peak_value = 0.0;
            for d in &raw {
                if d.w.abs() > peak {
                    peak = d.w.abs();
                    peak_value = d.w;
                }
            }
            if !(peak.is_finite() && peak > 0.0) {
                return Err(RitzPlateError::ModeVanishesAtNodes { mode: r });
            }
            let scale = 1.0 / peak_value;
            let shape = raw
                .iter()
                // `+ 0.0` turns −0.0 (clamped root) into 0.0 for a tidy file.
                .map(|d| vec![scale * d.w + 0.0, scale * d.w_y + 0.0, -scale * d.w_x + 0.0])
                .collect();
            out_modes.push(Mode {
                frequency_hz: modes.omega_rad_s[r] / (2.0 * std::f64::consts::PI),
                damping_ratio,
                // The coefficients are mass-normalised (aᵀ M a = 1 kg).
                modal_mass_kg: scale * scale,
                shape,
            });
        }

        let model = ModalModel {
            format: MODAL_MODEL_FORMAT.to_string(),
            name: name.to_string(),
            description: self.describe(basis),
            nodes,
            components: vec![Component::Tz, Component::Rx, Component::Ry],
            modes: out_modes,
        };
        model.validate()?;
        Ok(model)
    }

    /// One-line account of the model, for the modal model's description.
    pub fn describe(&self, basis: &RitzBasis) -> String {
        format!(
            "Rayleigh-Ritz Kirchhoff plate, clamped root edge (y = 0), other edges free; \
             root chord {} m, tip chord {} m, span {} m, tip leading-edge offset {} m, \
             thickness {} m, E {} Pa, nu {}, rho {} kg/m^3; basis eta^2 P_i(xi) P_j(eta), \
             degrees {} x {} (dwt::structure::ritz_plate)",
            self.root_chord_m,
            self.tip_chord_m,
            self.span_m,
            self.tip_le_offset_m,
            self.thickness_m,
            self.youngs_modulus_pa,
            self.poisson_ratio,
            self.density_kg_m3,
            basis.chord_degree,
            basis.span_degree
        )
    }
}

impl RitzModes {
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.omega_rad_s
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }

    /// Frequency parameters λ = ω L² √(ρh/D) with the given reference length L.
    pub fn frequency_parameters(&self, length_m: f64) -> Vec<f64> {
        let p = &self.plate;
        let factor = length_m * length_m * (p.areal_density() / p.flexural_rigidity()).sqrt();
        self.omega_rad_s.iter().map(|w| w * factor).collect()
    }

    pub fn n_modes(&self) -> usize {
        self.omega_rad_s.len()
    }

    fn derivatives_mapped(&self, mode: usize, xi: f64, eta: f64) -> PhysicalDerivatives {
        if mode >= self.coefficients.ncols() {
            return PhysicalDerivatives::default();
        }
        let nc = self.basis.chord_degree + 1;
        let chord = shifted_legendre(self.basis.chord_degree, xi);
        let span = span_functions(self.basis.span_degree, eta);
        let a = self.coefficients.column(mode);
        let mut r = ReferenceDerivatives::default();
        for (j, g) in span.iter().enumerate() {
            for (i, f) in chord.iter().enumerate() {
                let c = a[i + nc * j];
                r.w += c * f[0] * g[0];
                r.w_xi += c * f[1] * g[0];
                r.w_eta += c * f[0] * g[1];
                r.w_xixi += c * f[2] * g[0];
                r.w_xieta += c * f[1] * g[1];
                r.w_etaeta += c * f[0] * g[2];
            }
        }
        PhysicalDerivatives::from_reference(&r, &self.plate.map_at(xi, eta))
    }

    /// Deflection and slopes of mode `mode` (mass-normalised) at mapped coordinates (ξ, η);
    /// zero for a mode index out of range.
    pub fn deflection_mapped(&self, mode: usize, xi: f64, eta: f64) -> Deflection {
        let p = self.derivatives_mapped(mode, xi, eta);
        Deflection {
            w: p.w,
            w_x: p.w_x,
            w_y: p.w_y,
        }
    }

    /// Deflection and slopes of mode `mode` (mass-normalised) at a physical point (x, y).
    pub fn deflection(&self, mode: usize, x: f64, y: f64) -> Deflection {
        let (xi, eta) = self.plate.mapped(x, y);
        self.deflection_mapped(mode, xi, eta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rectangle(span: f64, chord: f64) -> TrapezoidPlate {
        TrapezoidPlate {
            root_chord_m: chord,
            tip_chord_m: chord,
            span_m: span,
            tip_le_offset_m: 0.0,
            thickness_m: 0.002,
            youngs_modulus_pa: 70e9,
            poisson_ratio: 0.3,
            density_kg_m3: 2700.0,
        }
    }

    fn paper_like() -> TrapezoidPlate {
        TrapezoidPlate {
            root_chord_m: 2.54,
            tip_chord_m: 1.27,
            span_m: 2.54,
            tip_le_offset_m: 0.635,
            thickness_m: 0.03,
            youngs_modulus_pa: 71e9,
            poisson_ratio: 0.33,
            density_kg_m3: 2700.0,
        }
    }

    fn check_lambdas(plate: &TrapezoidPlate, length: f64, reference: &[f64], tol: f64) {
        let modes = plate.solve(&RitzBasis::default()).unwrap();
        let lam = modes.frequency_parameters(length);
        for (r, (&got, &want)) in lam.iter().zip(reference).enumerate() {
            let err = (got - want) / want;
            eprintln!(
                "mode {}: lambda {got:.5} reference {want} error {:+.4} %",
                r + 1,
                100.0 * err
            );
            assert!(
                err.abs() < tol,
                "mode {}: lambda {got} vs {want} ({:+.3} %)",
                r + 1,
                100.0 * err
            );
        }
    }

    #[test]
    fn ritz_square_cantilever_matches_converged_values() {
        check_lambdas(
            &rectangle(1.0, 1.0),
            1.0,
            &[3.4710, 8.5064, 21.284, 27.199, 30.955, 54.185],
            0.005,
        );
    }

    #[test]
    fn ritz_long_cantilever_l_over_w_2() {
        // L = 2 (span from the clamp), W = 1 (chord); λ uses L.
        check_lambdas(&rectangle(2.0, 1.0), 2.0, &[3.4393, 14.802, 21.434, 48.178], 0.005);
    }

    #[test]
    fn ritz_lambda_independent_of_size_and_material() {
        let a = rectangle(1.0, 1.0).solve(&RitzBasis::new(6, 8)).unwrap();
        let mut p = rectangle(3.0, 3.0);
        p.thickness_m = 0.05;
        p.youngs_modulus_pa = 200e9;
        p.density_kg_m3 = 7800.0;
        p.poisson_ratio = 0.3;
        let b = p.solve(&RitzBasis::new(6, 8)).unwrap();
        for (x, y) in a
            .frequency_parameters(1.0)
            .iter()
            .zip(b.frequency_parameters(3.0))
            .take(12)
        {
            assert!((x - y).abs() < 1e-9 * x, "{x} vs {y}");
        }
    }

    #[test]
    fn ritz_quadrature_mass_matches_area() {
        let basis = RitzBasis::default();
        for plate in [
            paper_like(),
            rectangle(2.0, 1.0),
            TrapezoidPlate {
                tip_le_offset_m: -0.9,
                ..paper_like()
            },
        ] {
            let m = plate.generalised_mass(&basis, |_, _| 1.0).unwrap();
            assert!(
                (m - plate.mass_kg()).abs() < 1e-12 * plate.mass_kg(),
                "{m} vs {}",
                plate.mass_kg()
            );
            // ∫ y² dA = c_r s³/3 + (c_t − c_r) s³/4 exercises the taper of the map.
            let s = plate.span_m;
            let want = plate.areal_density()
                * (plate.root_chord_m * s.powi(3) / 3.0 + (plate.tip_chord_m - plate.root_chord_m) * s.powi(3) / 4.0);
            let got = plate.generalised_mass(&basis, |_, y| y).unwrap();
            assert!((got - want).abs() < 1e-12 * want, "{got} vs {want}");
        }
        // Parallelogram: ∫ x² dA over x ∈ [o η, o η + c], exact: c s (c²/3 + o c/2 + o²/3).
        let p = TrapezoidPlate {
            tip_le_offset_m: 0.7,
            ..rectangle(1.5, 1.0)
        };
        let (c, o, s) = (1.0, 0.7, 1.5);
        let want = p.areal_density() * c * s * (c * c / 3.0 + o * c / 2.0 + o * o / 3.0);
        let got = p.generalised_mass(&basis, |x, _| x).unwrap();
        assert!((got - want).abs() < 1e-12 * want, "{got} vs {want}");
    }

    #[test]
    fn ritz_second_derivatives_of_the_map() {
        // A cubic in (x, y) through the tapered, swept map, derived by finite differences in
        // (ξ, η), must give back its exact physical derivatives.
        let plate = paper_like();
        let f = |x: f64, y: f64| 0.3 * x * x * x - 0.7 * x * x * y + 1.1 * x * y * y + 0.4 * y * y * y + 0.2 * x * y;
        let exact = |x: f64, y: f64| {
            (
                0.9 * x * x - 1.4 * x * y + 1.1 * y * y + 0.2 * y,
                -0.7 * x * x + 2.2 * x * y + 1.2 * y * y + 0.2 * x,
                1.8 * x - 1.4 * y,
                2.2 * x + 2.4 * y,
                -1.4 * x + 2.2 * y + 0.2,
            )
        };
        let g = |xi: f64, eta: f64| {
            let (x, y) = plate.point(xi, eta);
            f(x, y)
        };
        let h = 1e-4;
        for &(xi, eta) in &[(0.2, 0.3), (0.8, 0.9), (0.5, 0.05), (0.05, 0.6)] {
            let r = ReferenceDerivatives {
                w: g(xi, eta),
                w_xi: (g(xi + h, eta) - g(xi - h, eta)) / (2.0 * h),
                w_eta: (g(xi, eta + h) - g(xi, eta - h)) / (2.0 * h),
                w_xixi: (g(xi + h, eta) - 2.0 * g(xi, eta) + g(xi - h, eta)) / (h * h),
                w_xieta: (g(xi + h, eta + h) - g(xi + h, eta - h) - g(xi - h, eta + h) + g(xi - h, eta - h))
                    / (4.0 * h * h),
                w_etaeta: (g(xi, eta + h) - 2.0 * g(xi, eta) + g(xi, eta - h)) / (h * h),
            };
            let p = PhysicalDerivatives::from_reference(&r, &plate.map_at(xi, eta));
            let (x, y) = plate.point(xi, eta);
            let (wx, wy, wxx, wyy, wxy) = exact(x, y);
            for (got, want) in [(p.w_x, wx), (p.w_y, wy), (p.w_xx, wxx), (p.w_yy, wyy), (p.w_xy, wxy)] {
                assert!(
                    (got - want).abs() < 1e-5 * (1.0 + want.abs()),
                    "({xi}, {eta}): {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn ritz_legendre_tables_match_finite_differences() {
        let h = 1e-5;
        for &t in &[0.0, 0.13, 0.5, 0.91, 1.0] {
            let a = span_functions(11, t);
            let ap = span_functions(11, t + h);
            let am = span_functions(11, t - h);
            for n in 0..=11 {
                let d1 = (ap[n][0] - am[n][0]) / (2.0 * h);
                let d2 = (ap[n][0] - 2.0 * a[n][0] + am[n][0]) / (h * h);
                assert!((a[n][1] - d1).abs() < 1e-5 * (1.0 + d1.abs()), "n {n} t {t}");
                assert!(
                    (a[n][2] - d2).abs() < 1e-3 * (1.0 + d2.abs()),
                    "n {n} t {t}: {} vs {d2}",
                    a[n][2]
                );
            }
        }
        // Gauss rule integrates t^(2n−1) exactly.
        let (x, w) = gauss_legendre_01(7);
        for k in 0..14 {
            let s: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(k)).sum();
            assert!((s - 1.0 / (k as f64 + 1.0)).abs() < 1e-14, "k {k}: {s}");
        }
    }

    #[test]
    fn ritz_swept_plate_matrices_symmetric_and_mirror_invariant() {
        let swept = TrapezoidPlate {
            tip_le_offset_m: 0.6,
            ..rectangle(1.0, 1.0)
        };
        let (k, m) = swept.assemble(&RitzBasis::new(5, 7)).unwrap();
        let asym = |a: &DMatrix<f64>| (a - a.transpose()).amax() / a.amax();
        assert!(asym(&k) < 1e-14 && asym(&m) < 1e-14);
        let m_eig = SymmetricEigen::new(m.clone()).eigenvalues;
        assert!(m_eig.min() > 0.0, "mass matrix not positive definite: {}", m_eig.min());
        // The same quadrature gives the exact mass ρh · area (w = 1 is not in the basis).
        assert!((swept.generalised_mass(&RitzBasis::new(5, 7), |_, _| 1.0).unwrap() - swept.mass_kg()).abs() < 1e-12);

        let basis = RitzBasis::default();
        let a = swept.solve(&basis).unwrap().frequency_parameters(1.0);
        let mirrored = TrapezoidPlate {
            tip_le_offset_m: -0.6,
            ..swept
        };
        let b = mirrored.solve(&basis).unwrap().frequency_parameters(1.0);
        let rect = rectangle(1.0, 1.0).solve(&basis).unwrap().frequency_parameters(1.0);
        for r in 0..12 {
            assert!((a[r] - b[r]).abs() < 1e-8 * a[r], "mode {r}: {} vs {}", a[r], b[r]);
            assert!(a[r].is_finite() && a[r] > 0.0);
        }
        // Shearing a unit square (same streamwise chord and span) lengthens the load path:
        // λ on the span falls below the rectangle's, while λ on the swept edge length
        // L_s = √(s² + o²) stays above it (a streamwise clamp is stiffer than a normal one).
        let ls2 = 1.0 + 0.6 * 0.6;
        assert!(
            a[0] < rect[0] && a[0] * ls2 > rect[0] && a[0] * ls2 < 1.3 * rect[0],
            "{} vs rectangle {}",
            a[0],
            rect[0]
        );
    }

    #[test]
    fn ritz_frequencies_decrease_as_basis_grows() {
        for plate in [
            paper_like(),
            TrapezoidPlate {
                tip_le_offset_m: 0.5,
                ..rectangle(1.0, 0.8)
            },
        ] {
            // Same quadrature for every basis, so the discrete spaces are strictly nested.
            let quad = |p: usize, q: usize| RitzBasis {
                chord_degree: p,
                span_degree: q,
                chord_points: 14,
                span_points: 24,
            };
            let mut previous: Option<Vec<f64>> = None;
            for (p, q) in [(3, 5), (4, 6), (5, 7), (6, 8), (7, 9), (8, 10), (9, 11)] {
                let f = plate.solve(&quad(p, q)).unwrap().frequencies_hz();
                if let Some(prev) = &previous {
                    for r in 0..12 {
                        assert!(
                            f[r] <= prev[r] * (1.0 + 1e-10),
                            "basis {p}x{q}, mode {r}: {} > {}",
                            f[r],
                            prev[r]
                        );
                    }
                }
                previous = Some(f);
            }
        }
    }

    #[test]
    fn ritz_first_twelve_modes_converged_in_default_basis() {
        for plate in [paper_like(), rectangle(1.2, 0.7)] {
            let a = plate.solve(&RitzBasis::default()).unwrap().frequencies_hz();
            let b = plate.solve(&RitzBasis::new(13, 15)).unwrap().frequencies_hz();
            for r in 0..12 {
                let err = (a[r] - b[r]) / b[r];
                assert!((0.0..2e-3).contains(&err), "mode {r}: {} vs {} ({err:e})", a[r], b[r]);
            }
        }
    }

    #[test]
    fn ritz_modal_model_normalisation_and_nodes() {
        let plate = paper_like();
        let mm = plate.modal_model("paper", 6, 10, 10, 0.02).unwrap();
        mm.validate().unwrap();
        assert_eq!(mm.n_nodes(), 100);
        assert_eq!(mm.n_modes(), 6);
        assert_eq!(mm.components, vec![Component::Tz, Component::Rx, Component::Ry]);
        assert_eq!(mm.nodes[0].id, 1);
        assert_eq!((mm.nodes[0].x_m, mm.nodes[0].y_m), (0.0, 0.0));
        let te_root = &mm.nodes[9];
        assert_eq!((te_root.id, te_root.x_m, te_root.y_m), (10, 2.54, 0.0));
        let le_tip = &mm.nodes[90];
        assert_eq!(le_tip.id, 91);
        assert!((le_tip.x_m - 0.635).abs() < 1e-12 && (le_tip.y_m - 2.54).abs() < 1e-12);
        let te_tip = &mm.nodes[99];
        assert!((te_tip.x_m - 1.905).abs() < 1e-12 && te_tip.z_m == 0.0);
        for (i, n) in mm.nodes.iter().enumerate() {
            assert_eq!(mm.node_index(n.id), Some(i));
        }

        let modes = plate.solve(&RitzBasis::default()).unwrap();
        let freqs = modes.frequencies_hz();
        for (r, mode) in mm.modes.iter().enumerate() {
            assert!((mode.frequency_hz - freqs[r]).abs() < 1e-12 * freqs[r]);
            assert_eq!(mode.damping_ratio, 0.02);
            let tz: Vec<f64> = mode.shape.iter().map(|s| s[0]).collect();
            let (imax, max) =
                tz.iter().enumerate().fold(
                    (0, 0.0_f64),
                    |acc, (i, v)| if v.abs() > acc.1.abs() { (i, *v) } else { acc },
                );
            assert!((max - 1.0).abs() < 1e-12, "mode {r}: peak {max} at {imax}");
            // Clamped root row: no deflection and no spanwise slope.
            for row in &mode.shape[..10] {
                assert!(row[0].abs() < 1e-12 && row[1].abs() < 1e-12 && row[2].abs() < 1e-12);
            }
            // Modal mass equals ρh ∫ w² of the normalised shape.
            let scale = mode.shape[imax][0] / modes.deflection(r, mm.nodes[imax].x_m, mm.nodes[imax].y_m).w;
            let mass = plate
                .generalised_mass(&RitzBasis::default(), |x, y| scale * modes.deflection(r, x, y).w)
                .unwrap();
            assert!(
                (mass - mode.modal_mass_kg).abs() < 1e-9 * mass,
                "{mass} vs {}",
                mode.modal_mass_kg
            );
            // Rotations are the slopes with the right-hand-rule signs.
            let h = 1e-6;
            let n = &mm.nodes[55];
            let w = |x: f64, y: f64| scale * modes.deflection(r, x, y).w;
            let dwdx = (w(n.x_m + h, n.y_m) - w(n.x_m - h, n.y_m)) / (2.0 * h);
            let dwdy = (w(n.x_m, n.y_m + h) - w(n.x_m, n.y_m - h)) / (2.0 * h);
            assert!((mode.shape[55][1] - dwdy).abs() < 1e-6 * (1.0 + dwdy.abs()));
            assert!((mode.shape[55][2] + dwdx).abs() < 1e-6 * (1.0 + dwdx.abs()));
        }
        // The first mode is bending: every tip node moves up.
        assert!(mm.modes[0].shape[90..].iter().all(|s| s[0] > 0.0));
        // Round trip through JSON.
        let back = ModalModel::from_json_str(&mm.to_json_pretty(), "test").unwrap();
        // (serde_json without its float_roundtrip feature may move the last bit of a float.)
        assert_eq!((back.n_nodes(), back.n_modes()), (mm.n_nodes(), mm.n_modes()));
        for (a, b) in back.nodes.iter().zip(&mm.nodes) {
            assert!(a.id == b.id && (a.x_m - b.x_m).abs() < 1e-14 && (a.y_m - b.y_m).abs() < 1e-14);
        }
        for (a, b) in back.modes.iter().zip(&mm.modes) {
            assert!((a.frequency_hz - b.frequency_hz).abs() < 1e-12 * b.frequency_hz);
            for (ra, rb) in a.shape.iter().zip(&b.shape) {
                for (x, y) in ra.iter().zip(rb) {
                    assert!((x - y).abs() < 1e-14 && x.is_sign_negative() == y.is_sign_negative());
                }
            }
        }
        // No "-0.0" clutter in the file.
        assert!(!mm.to_json_pretty().contains("-0.0,") && !mm.to_json_pretty().contains("-0.0\n"));
    }

    #[test]
    fn ritz_rejects_bad_input() {
        let good = paper_like();
        let cases: Vec<(TrapezoidPlate, &str)> = vec![
            (
                TrapezoidPlate {
                    thickness_m: -0.01,
                    ..good
                },
                "thickness_m",
            ),
            (
                TrapezoidPlate {
                    thickness_m: 0.0,
                    ..good
                },
                "thickness_m",
            ),
            (
                TrapezoidPlate {
                    thickness_m: 5.0,
                    ..good
                },
                "thickness_m",
            ),
            (
                TrapezoidPlate {
                    root_chord_m: 0.0,
                    ..good
                },
                "root_chord_m",
            ),
            (
                TrapezoidPlate {
                    tip_chord_m: -1.0,
                    ..good
                },
                "tip_chord_m",
            ),
            (
                TrapezoidPlate {
                    span_m: f64::NAN,
                    ..good
                },
                "span_m",
            ),
            (
                TrapezoidPlate {
                    youngs_modulus_pa: 0.0,
                    ..good
                },
                "youngs_modulus_pa",
            ),
            (
                TrapezoidPlate {
                    density_kg_m3: -2700.0,
                    ..good
                },
                "density_kg_m3",
            ),
            (
                TrapezoidPlate {
                    poisson_ratio: 0.5,
                    ..good
                },
                "poisson_ratio",
            ),
            (
                TrapezoidPlate {
                    poisson_ratio: -1.0,
                    ..good
                },
                "poisson_ratio",
            ),
            (
                TrapezoidPlate {
                    tip_le_offset_m: f64::INFINITY,
                    ..good
                },
                "tip_le_offset_m",
            ),
        ];
        for (plate, field) in cases {
            match plate.solve(&RitzBasis::default()) {
                Err(RitzPlateError::Invalid { field: f, value, .. }) => {
                    assert_eq!(f, field);
                    assert!(!value.is_empty());
                }
                other => panic!("{field}: expected Invalid, got {other:?}"),
            }
            assert!(plate.modal_model("x", 3, 4, 4, 0.02).is_err());
        }
        let err = TrapezoidPlate {
            thickness_m: -0.01,
            ..good
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(err.contains("thickness_m") && err.contains("-0.01"), "{err}");

        let field_of = |r: Result<ModalModel, RitzPlateError>| match r {
            Err(RitzPlateError::Invalid { field, .. }) => field,
            other => panic!("expected Invalid, got {other:?}"),
        };
        assert_eq!(field_of(good.modal_model("x", 0, 4, 4, 0.02)), "n_modes");
        assert_eq!(field_of(good.modal_model("x", 121, 4, 4, 0.02)), "n_modes");
        assert_eq!(field_of(good.modal_model("x", 3, 1, 4, 0.02)), "nodes_chordwise");
        assert_eq!(field_of(good.modal_model("x", 3, 4, 0, 0.02)), "nodes_spanwise");
        assert_eq!(field_of(good.modal_model("x", 3, 4, 4, 1.0)), "damping_ratio");
        assert_eq!(field_of(good.modal_model("x", 3, 4, 4, f64::NAN)), "damping_ratio");
        assert_eq!(field_of(good.modal_model("x", 3, 4, 4, -0.1)), "damping_ratio");

        let basis_field = |b: RitzBasis| match good.solve(&b) {
            Err(RitzPlateError::Invalid { field, .. }) => field,
            other => panic!("expected Invalid, got {other:?}"),
        };
        assert_eq!(basis_field(RitzBasis::new(31, 5)), "basis.chord_degree");
        assert_eq!(basis_field(RitzBasis::new(5, 31)), "basis.span_degree");
        assert_eq!(
            basis_field(RitzBasis {
                chord_points: 3,
                ..RitzBasis::new(5, 5)
            }),
            "basis.chord_points"
        );
        assert_eq!(
            basis_field(RitzBasis {
                span_points: 7,
                ..RitzBasis::new(5, 5)
            }),
            "basis.span_points"
        );
        assert_eq!(
            basis_field(RitzBasis {
                span_points: 1000,
                ..RitzBasis::new(5, 5)
            }),
            "basis.span_points"
        );
    }
}
