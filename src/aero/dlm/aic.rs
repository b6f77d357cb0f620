//! The normalwash matrix D(M, k) = D0 + D1 + D2 of a mesh and its LU factors.
//!
//! For a receiving collocation point r and a sending box s (semi-width e of its doublet line,
//! streamwise chord Δx_s) the increment is the spanwise integral over the doublet line
//!   D1_rs + D2_rs = Δx_s/(8π) ∫_{−e}^{e} [P1(η)/r1² + P2(η)/r1⁴] dη
//! with P1, P2 replaced by polynomials through their values at η = −e, 0, e (parabolic, Rodden
//! 1971 eqs 28-30, 37-39) or at η = −e, −e/2, 0, e/2, e (quartic, Rodden 1998 eqs 15-19, 28-32),
//! and the rational integrals done in closed form. We write η = ȳ + t, expand the polynomial in t
//! (coefficients c_n) and use
//!   H_n = ∫ t^n/(t² + z̄²) dt,  G_n = ∫ t^n/(t² + z̄²)² dt   over t ∈ [−e − ȳ, e − ȳ],
//! which are Rodden 1998's eqs 20-22 and 33-34 regrouped; in the coplanar limit |z̄| ≤ 0.001 e
//! (the threshold of NASTRAN and Rodden) H_0 is Mangler's finite part 2e/(ȳ² − e²) and D2 = 0.

use super::integrals::IntegralApprox;
use super::kernel::{incremental_numerators_phase, KernelConsts, KernelPoint};
use crate::aero::error::{invalid, AeroError};
use crate::aero::geometry::mesh::{AeroBox, AeroMesh, Symmetry};
use crate::aero::vlm;
use crate::aero::C64;
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Spanwise approximation of the kernel numerator (and the integral fit that goes with it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DlmKernel {
    /// Rodden, Giesing & Kálmán 1971: parabola through 3 points, Laschka's integrals (PanelAero's
    /// default, the reference numbers of docs/references.md).
    Parabolic,
    /// Rodden, Taylor & McIntosh 1998: quartic through 5 points, Desmarais' integrals; accurate
    /// for boxes of larger aspect ratio.
    #[default]
    Quartic,
}

impl DlmKernel {
    fn approx(self) -> IntegralApprox {
        match self {
            DlmKernel::Parabolic => IntegralApprox::Laschka,
            DlmKernel::Quartic => IntegralApprox::Desmarais,
        }
    }
}

/// Sending-box constants.
#[derive(Debug, Clone, Copy)]
struct Sender {
    mid: [f64; 3],
    e: f64,
    tan_sweep: f64,
    cos_g: f64,
    sin_g: f64,
    gamma: f64,
    chord: f64,
    a: [f64; 3],
    b: [f64; 3],
}

impl Sender {
    fn new(s: &AeroBox) -> Sender {
        let (a, b) = (s.doublet_in, s.doublet_out);
        let dy = b[1] - a[1];
        let dz = b[2] - a[2];
        let e = 0.5 * (dy * dy + dz * dz).sqrt();
        let gamma = dz.atan2(dy);
        Sender {
            mid: [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, (a[2] + b[2]) / 2.0],
            e,
            tan_sweep: (b[0] - a[0]) / (2.0 * e),
            cos_g: gamma.cos(),
            sin_g: gamma.sin(),
            gamma,
            chord: s.chord_m,
            a,
            b,
        }
    }
}

/// Receiving-point constants.
#[derive(Debug, Clone, Copy)]
struct Receiver {
    p: [f64; 3],
    n: [f64; 3],
    gamma: f64,
}

impl Receiver {
    fn new(r: &AeroBox) -> Receiver {
        Receiver {
            p: r.collocation,
            n: r.normal,
            gamma: (-r.normal[1]).atan2(r.normal[2]),
        }
    }
}

/// H_0..H_4 (with the coplanar finite part) and G_0..G_4 (zero when coplanar).
#[inline]
fn span_integrals(ybar: f64, z: f64, e: f64, nonplanar: bool) -> ([f64; 5], [f64; 5]) {
    let ta = -e - ybar;
    let tb = e - ybar;
    let z2 = z * z;
    let ua = ta * ta + z2;
    let ub = tb * tb + z2;
    let l = (ub / ua).ln();
    let h0 = if nonplanar {
        let az = z.abs();
        ((tb / az).atan() - (ta / az).atan()) / az
    } else {
        2.0 * e / (ybar * ybar - e * e)
    };
    let h = [
        h0,
        0.5 * l,
        2.0 * e - z2 * h0,
        0.5 * (tb * tb - ta * ta) - 0.5 * z2 * l,
        (tb * tb * tb - ta * ta * ta) / 3.0 - 2.0 * e * z2 + z2 * z2 * h0,
    ];
    if !nonplanar {
        return (h, [0.0; 5]);
    }
    let g0 = (tb / ub - ta / ua) / (2.0 * z2) + h0 / (2.0 * z2);
    let g1 = -0.5 / ub + 0.5 / ua;
    let g = [
        g0,
        g1,
        h0 - z2 * g0,
        0.5 * l - z2 * g1,
        2.0 * e - 2.0 * z2 * h0 + z2 * z2 * g0,
    ];
    (h, g)
}

/// Σ c_n I_n for the polynomial P(η) = Σ p_m η^m (m = 0..4) rewritten in t = η − ȳ.
#[inline]
fn poly_integral(p: [C64; 5], ybar: f64, i: &[f64; 5]) -> C64 {
    let y = ybar;
    let c0 = p[0] + p[1] * y + p[2] * (y * y) + p[3] * (y * y * y) + p[4] * (y * y * y * y);
    let c1 = p[1] + p[2] * (2.0 * y) + p[3] * (3.0 * y * y) + p[4] * (4.0 * y * y * y);
    let c2 = p[2] + p[3] * (3.0 * y) + p[4] * (6.0 * y * y);
    let c3 = p[3] + p[4] * (4.0 * y);
    let c4 = p[4];
    c0 * i[0] + c1 * i[1] + c2 * i[2] + c3 * i[3] + c4 * i[4]
}

/// Polynomial coefficients [C, B, A, D, E] of P(η) from samples.
#[inline]
fn fit(kernel: DlmKernel, v: &[C64; 5], e: f64) -> [C64; 5] {
    let z = C64::new(0.0, 0.0);
    match kernel {
        // samples at −e, 0, e in v[0], v[2], v[4]
        DlmKernel::Parabolic => [
            v[2],                                       // Rodden 1971 eq 30
            (v[4] - v[0]) / (2.0 * e),                  // eq 29
            (v[0] - v[2] * 2.0 + v[4]) / (2.0 * e * e), // eq 28
            z,
            z,
        ],
        // samples at −e, −e/2, 0, e/2, e
        DlmKernel::Quartic => [
            v[2],                                                                                 // 1998 eq 17
            (v[0] - v[1] * 8.0 + v[3] * 8.0 - v[4]) / (6.0 * e),                                  // eq 16
            -(v[0] - v[1] * 16.0 + v[2] * 30.0 - v[3] * 16.0 + v[4]) / (6.0 * e * e),             // eq 15
            -(v[0] - v[1] * 2.0 + v[3] * 2.0 - v[4]) * (2.0 / (3.0 * e * e * e)),                 // eq 18
            (v[0] - v[1] * 4.0 + v[2] * 6.0 - v[3] * 4.0 + v[4]) * (2.0 / (3.0 * e * e * e * e)), // eq 19
        ],
    }
}

/// A doublet-line end point shared by spanwise-neighbouring boxes of one surface: the kernel
/// and the trailing-vortex velocity there are evaluated once per receiving point.
#[derive(Debug, Clone, Copy)]
struct EdgePoint {
    p: [f64; 3],
    cos_g: f64,
    sin_g: f64,
    gamma: f64,
}

/// The sending boxes (the mesh, or its mirror image) with their shared edge points.
struct SenderSet {
    senders: Vec<Sender>,
    edges: Vec<EdgePoint>,
    /// Per sender: indices of its η = −e and η = +e edge points.
    ends: Vec<(usize, usize)>,
    sign: f64,
}

impl SenderSet {
    fn new(boxes: &[AeroBox], sign: f64) -> SenderSet {
        let senders: Vec<Sender> = boxes.iter().map(Sender::new).collect();
        let mut edges: Vec<EdgePoint> = Vec::new();
        let mut index = std::collections::HashMap::new();
        let mut ends = Vec::with_capacity(senders.len());
        for (b, s) in boxes.iter().zip(&senders) {
            let mut id = |p: [f64; 3]| -> usize {
                let key = (b.surface, p.map(f64::to_bits));
                *index.entry(key).or_insert_with(|| {
                    edges.push(EdgePoint {
                        p,
                        cos_g: s.cos_g,
                        sin_g: s.sin_g,
                        gamma: s.gamma,
                    });
                    edges.len() - 1
                })
            };
            ends.push((id(s.a), id(s.b)));
        }
        SenderSet {
            senders,
            edges,
            ends,
            sign,
        }
    }
}

/// e^{−i θ}
#[inline]
fn phase(theta: f64) -> C64 {
    let (s, c) = theta.sin_cos();
    C64::new(c, -s)
}

/// cos and sin of γr − γs (no trigonometry for the common coplanar case).
#[inline]
fn relative_dihedral(gamma_r: f64, gamma_s: f64) -> (f64, f64) {
    if gamma_r == gamma_s {
        (1.0, 0.0)
    } else {
        let (s, c) = (gamma_r - gamma_s).sin_cos();
        (c, s)
    }
}

/// Kernel numerators at a doublet-line point `q` of a sender with frame (cos γs, sin γs), with
/// the relative dihedral (cos, sin)(γr − γs) and the phase e^{−i ω (x_r − x_q)/V} given.
#[inline]
#[allow(clippy::too_many_arguments)]
fn numerators_at(
    r: &Receiver,
    q: [f64; 3],
    cos_gs: f64,
    sin_gs: f64,
    rel: (f64, f64),
    ekx: C64,
    mach: f64,
    omega_v: f64,
    approx: IntegralApprox,
) -> (C64, C64) {
    let d = [r.p[0] - q[0], r.p[1] - q[1], r.p[2] - q[2]];
    let y0 = d[1] * cos_gs + d[2] * sin_gs;
    let z = d[2] * cos_gs - d[1] * sin_gs;
    let c = KernelConsts {
        mach,
        omega_v,
        cos_g: rel.0,
        sin_g: rel.1,
        approx,
    };
    incremental_numerators_phase(KernelPoint { x0: d[0], y0, z }, &c, ekx, z != 0.0)
}

/// D1 + D2 of sending box s at receiving point r, given the numerators at its two ends, the
/// receiver's phase e^{−i ω x_r/V} and the sender's interior-point phases e^{+i ω x_q/V}.
#[inline]
#[allow(clippy::too_many_arguments)]
fn increment(
    r: &Receiver,
    s: &Sender,
    ends: ((C64, C64), (C64, C64)),
    er: C64,
    eq: &[C64; 3],
    mach: f64,
    omega_v: f64,
    kernel: DlmKernel,
) -> C64 {
    let d = [r.p[0] - s.mid[0], r.p[1] - s.mid[1], r.p[2] - s.mid[2]];
    let ybar = d[1] * s.cos_g + d[2] * s.sin_g;
    let zbar = d[2] * s.cos_g - d[1] * s.sin_g;
    let e = s.e;
    let nonplanar = zbar.abs() > 1e-3 * e;
    let zero = C64::new(0.0, 0.0);
    let mut v1 = [zero; 5];
    let mut v2 = [zero; 5];
    (v1[0], v2[0]) = ends.0;
    (v1[4], v2[4]) = ends.1;
    let rel = relative_dihedral(r.gamma, s.gamma);
    for (pi, &(f, slot)) in interior_points(kernel).iter().enumerate() {
        let eta = f * e;
        let (p1, p2) = numerators_at(
            r,
            [
                s.mid[0] + eta * s.tan_sweep,
                s.mid[1] + eta * s.cos_g,
                s.mid[2] + eta * s.sin_g,
            ],
            s.cos_g,
            s.sin_g,
            rel,
            er * eq[pi],
            mach,
            omega_v,
            kernel.approx(),
        );
        v1[slot] = p1;
        v2[slot] = p2;
    }
    let (h, g) = span_integrals(ybar, zbar, e, nonplanar);
    let mut total = poly_integral(fit(kernel, &v1, e), ybar, &h);
    if nonplanar {
        total += poly_integral(fit(kernel, &v2, e), ybar, &g);
    }
    let out = total * (s.chord / (8.0 * std::f64::consts::PI));
    if out.re.is_finite() && out.im.is_finite() {
        out
    } else {
        // receiving point exactly on a trailing edge line of the sender (|ȳ| = e, z̄ = 0)
        zero
    }
}

/// Interior sample points (fraction of e, slot in the 5-point table) of each kernel.
#[inline]
fn interior_points(kernel: DlmKernel) -> &'static [(f64, usize)] {
    match kernel {
        DlmKernel::Parabolic => &[(0.0, 2)],
        DlmKernel::Quartic => &[(-0.5, 1), (0.0, 2), (0.5, 3)],
    }
}

/// Steady normalwash D0 (vortex lattice, Prandtl-Glauert) from the bound vortex and the two
/// trailing legs' velocities (evaluated at the shared edge points, stretched).
#[inline]
fn steady(r_stretched: [f64; 3], r: &Receiver, s: &Sender, beta: f64, legs: ([f64; 3], [f64; 3])) -> f64 {
    let a = vlm::stretch(s.a, beta);
    let b = vlm::stretch(s.b, beta);
    let vb = vlm::segment(r_stretched, a, b, 1e-14 * 4.0 * s.e * s.e);
    let (la, lb) = legs;
    let w: f64 = (0..3).map(|i| (vb[i] + lb[i] - la[i]) * r.n[i]).sum();
    w * 0.5 * s.chord
}

/// Check a Mach number and reduced frequency before any work.
pub fn check_condition(mach: f64, k: f64, b_ref: f64) -> Result<(), AeroError> {
    if !(mach.is_finite() && (0.0..1.0).contains(&mach)) {
        return Err(invalid(
            "mach",
            mach,
            "must be in [0, 1): the doublet-lattice method is subsonic",
        ));
    }
    if !(k.is_finite() && k >= 0.0) {
        return Err(invalid("reduced_frequencies", k, "must be finite and >= 0"));
    }
    if !(b_ref.is_finite() && b_ref > 0.0) {
        return Err(invalid("reference_chord_m", 2.0 * b_ref, "must be finite and > 0"));
    }
    Ok(())
}

/// The normalwash matrix D(M, k) of a mesh (column s: box s, row r: collocation point r), with the
/// mirror image added (symmetric) or subtracted (antisymmetric) for a half-span model.
/// Rows are computed in parallel; within a row the kernel at each shared box edge is evaluated once.
pub fn normalwash_matrix(
    mesh: &AeroMesh,
    mach: f64,
    k: f64,
    b_ref: f64,
    kernel: DlmKernel,
) -> Result<DMatrix<C64>, AeroError> {
    check_condition(mach, k, b_ref)?;
    let n = mesh.n_boxes();
    let recv: Vec<Receiver> = mesh.boxes.iter().map(Receiver::new).collect();
    let mut sets = vec![SenderSet::new(&mesh.boxes, 1.0)];
    match mesh.symmetry {
        Symmetry::None => {}
        Symmetry::Symmetric => sets.push(SenderSet::new(&mesh.mirrored_boxes(), 1.0)),
        Symmetry::Antisymmetric => sets.push(SenderSet::new(&mesh.mirrored_boxes(), -1.0)),
    }
    let beta = (1.0 - mach * mach).sqrt();
    let omega_v = k / b_ref;
    let approx = kernel.approx();
    // phases e^{+i ω x_q/V} of every edge point and every sender's interior points
    let edge_phase: Vec<Vec<C64>> = sets
        .iter()
        .map(|set| set.edges.iter().map(|q| phase(-omega_v * q.p[0])).collect())
        .collect();
    let interior_phase: Vec<Vec<[C64; 3]>> = sets
        .iter()
        .map(|set| {
            set.senders
                .iter()
                .map(|s| {
                    let mut out = [C64::new(1.0, 0.0); 3];
                    for (i, &(f, _)) in interior_points(kernel).iter().enumerate() {
                        out[i] = phase(-omega_v * (s.mid[0] + f * s.e * s.tan_sweep));
                    }
                    out
                })
                .collect()
        })
        .collect();
    let mut rows = vec![C64::new(0.0, 0.0); n * n];
    rows.par_chunks_mut(n).enumerate().for_each(|(ri, row)| {
        let r = &recv[ri];
        let rs = vlm::stretch(r.p, beta);
        let er = phase(omega_v * r.p[0]);
        for (si_set, set) in sets.iter().enumerate() {
            let legs: Vec<[f64; 3]> = set
                .edges
                .iter()
                .map(|q| vlm::semi_infinite(rs, vlm::stretch(q.p, beta), 1e-20))
                .collect();
            let kern: Vec<(C64, C64)> = if omega_v > 0.0 {
                set.edges
                    .iter()
                    .zip(&edge_phase[si_set])
                    .map(|(q, &eq)| {
                        let rel = relative_dihedral(r.gamma, q.gamma);
                        numerators_at(r, q.p, q.cos_g, q.sin_g, rel, er * eq, mach, omega_v, approx)
                    })
                    .collect()
            } else {
                Vec::new()
            };
            for (si, (s, &(ia, ib))) in set.senders.iter().zip(&set.ends).enumerate() {
                let mut v = C64::new(steady(rs, r, s, beta, (legs[ia], legs[ib])), 0.0);
                if omega_v > 0.0 {
                    v += increment(
                        r,
                        s,
                        (kern[ia], kern[ib]),
                        er,
                        &interior_phase[si_set][si],
                        mach,
                        omega_v,
                        kernel,
                    );
                }
                row[si] += v * set.sign;
            }
        }
    });
    Ok(DMatrix::from_row_slice(n, n, &rows))
}

/// D(M, k) of a mesh with its LU factors: Δcp = −D⁻¹ w without forming the inverse.
///
/// The factorisation is faer's blocked partial-pivoting LU: at 800 boxes it takes ~0.05 s where
/// nalgebra's unblocked `LU` takes ~0.23 s, which alone would miss the speed target (AIC + LU ten
/// times faster than PanelAero's 1.5-2 s); `examples/aic_timing.rs` prints both. It runs
/// sequentially (`Par::Seq`): faer's rayon-parallel LU left the next parallel AIC assembly 5-10x
/// slower on this shared 2-core machine, and the assembly is where the cores pay.
pub struct Aic {
    pub mach: f64,
    pub k: f64,
    lu: faer::Mat<C64>,
    fwd: Vec<usize>,
    bwd: Vec<usize>,
}

impl Aic {
    pub fn new(mesh: &AeroMesh, mach: f64, k: f64, b_ref: f64, kernel: DlmKernel) -> Result<Aic, AeroError> {
        let d = normalwash_matrix(mesh, mach, k, b_ref, kernel)?;
        Self::factor(&d, mach, k)
    }

    pub fn factor(d: &DMatrix<C64>, mach: f64, k: f64) -> Result<Aic, AeroError> {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::linalg::lu::partial_pivoting::factor::{lu_in_place, lu_in_place_scratch};
        let n = d.nrows();
        if n == 0 || d.ncols() != n {
            return Err(AeroError::SingularAic { mach, k });
        }
        let mut lu = faer::MatRef::from_column_major_slice(d.as_slice(), n, n).to_owned();
        let mut fwd = vec![0usize; n];
        let mut bwd = vec![0usize; n];
        let par = faer::Par::Seq;
        let mut buf = MemBuffer::new(lu_in_place_scratch::<usize, C64>(n, n, par, Default::default()));
        lu_in_place(
            lu.as_mut(),
            &mut fwd,
            &mut bwd,
            par,
            MemStack::new(&mut buf),
            Default::default(),
        );
        let diag: Vec<f64> = (0..n).map(|i| lu[(i, i)].norm()).collect();
        let max = diag.iter().cloned().fold(0.0, f64::max);
        let min = diag.iter().cloned().fold(f64::INFINITY, f64::min);
        if min.is_nan() || min <= 1e-13 * max || !max.is_finite() {
            return Err(AeroError::SingularAic { mach, k });
        }
        Ok(Aic { mach, k, lu, fwd, bwd })
    }

    pub fn n(&self) -> usize {
        self.fwd.len()
    }

    /// Pressure jumps Δcp (one column per normalwash column): solves D Δcp = −w.
    pub fn pressures(&self, w: &DMatrix<C64>) -> Result<DMatrix<C64>, AeroError> {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::linalg::lu::partial_pivoting::solve::{solve_in_place, solve_in_place_scratch};
        let n = self.n();
        let mut x = -w.clone();
        let (r, c) = x.shape();
        if r != n {
            return Err(crate::aero::error::invalid(
                "normalwash",
                format!("{r} rows"),
                format!("needs one row per box ({n})"),
            ));
        }
        let par = faer::Par::Seq;
        // the permutation arrays come from lu_in_place (new_checked verifies they are inverses)
        let perm = faer::perm::PermRef::new_checked(&self.fwd, &self.bwd, n);
        let mut buf = MemBuffer::new(solve_in_place_scratch::<usize, C64>(n, c, par));
        let view = faer::MatMut::from_column_major_slice_mut(x.as_mut_slice(), r, c);
        // L (unit lower) and U share the factored matrix
        solve_in_place(
            self.lu.as_ref(),
            self.lu.as_ref(),
            perm,
            view,
            par,
            MemStack::new(&mut buf),
        );
        if x.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())) {
            return Err(AeroError::SingularAic {
                mach: self.mach,
                k: self.k,
            });
        }
        Ok(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed-form spanwise integrals against Simpson quadrature of the same polynomial.
    #[test]
    fn span_integrals_match_quadrature_off_the_line() {
        let p = [
            C64::new(0.7, -0.2),
            C64::new(-0.3, 0.1),
            C64::new(0.5, 0.4),
            C64::new(0.2, -0.6),
            C64::new(-0.1, 0.3),
        ];
        let e = 0.4;
        for &(ybar, z) in &[(1.3, 0.0), (-0.9, 0.2), (0.1, 0.3), (0.05, 0.01), (3.0, 1.5)] {
            let nonplanar = z != 0.0;
            let (h, g) = span_integrals(ybar, z, e, nonplanar);
            let ih = poly_integral(p, ybar, &h);
            let ig = poly_integral(p, ybar, &g);
            let n = 200_000;
            let dh = 2.0 * e / n as f64;
            let (mut qh, mut qg) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
            for i in 0..=n {
                let eta = -e + i as f64 * dh;
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                let pv = p[0] + p[1] * eta + p[2] * eta * eta + p[3] * eta.powi(3) + p[4] * eta.powi(4);
                let u = (ybar - eta).powi(2) + z * z;
                qh += pv * (w / u);
                qg += pv * (w / (u * u));
            }
            qh *= dh / 3.0;
            qg *= dh / 3.0;
            assert!(
                (ih - qh).norm() < 1e-6 * qh.norm().max(1.0),
                "H at ({ybar},{z}): {ih} vs {qh}"
            );
            if nonplanar {
                assert!(
                    (ig - qg).norm() < 1e-6 * qg.norm().max(1.0),
                    "G at ({ybar},{z}): {ig} vs {qg}"
                );
            }
        }
    }

    #[test]
    fn quartic_fit_reproduces_a_quartic() {
        let e = 0.3;
        let f = |x: f64| C64::new(1.0 + 2.0 * x - x * x + 0.5 * x.powi(3) + 3.0 * x.powi(4), x);
        let v = [f(-e), f(-e / 2.0), f(0.0), f(e / 2.0), f(e)];
        let c = fit(DlmKernel::Quartic, &v, e);
        let want = [1.0, 2.0, -1.0, 0.5, 3.0];
        for i in 0..5 {
            assert!((c[i].re - want[i]).abs() < 1e-10, "{i}: {}", c[i]);
        }
        assert!((c[1].im - 1.0).abs() < 1e-12);
    }
}
