//! The controlled loop in the frequency domain over every root of the coupled rig: the p-k method on the
//! states of the rig (structure with the exciters' rods and coils) and its H∞ controller, with the exact
//! aero Q_mm(ik) and the exact signal path at each root's reduced frequency.
//!
//! Why not f = T(iω) f_ref on the bare structure (`path_pk`)? That equation is the same physics: with
//! Z_e = m s² + c s + k of the rods, the rig's M̃ q̈ + C̃ q̇ + K̃ q = Φ_mᵀ K_f I (paper eqs 13-14) and the
//! force on the structure f = K_f I − Z_e Φ_m q (eq 17) give Z̄(s) q = Φ_mᵀ f exactly (M̃ = M̄ + Φ_mᵀ m Φ_m,
//! nothing counted twice), and the rig has no input but the voltages, so f = T f_ref with
//! T = (I + G K)⁻¹ G K. But det(Z̄ − q∞ Φᵀ T(iω) F Q T̂) = 0 is solved there along the branches that start
//! at the bare structure's modes; the force loop's own poles (where T is singular at q∞ = 0) start no
//! branch there. Where the rods' mass is large against the modal masses those poles are the rig's low
//! modes, and one of them is what flutters first (swept plate with 5 kg exciters: a 2.5 Hz root, seen by
//! the eigenvalues and not by that sweep). Here every root of the coupled loop is a branch.
//!
//! The loop without air, f_ref → (rig under e = f_ref − f, u = K e), is ẋ = A_cl x + B_cl f_ref with
//!   A_cl = [A_r − B_r D_K C_f, B_r C_K; −B_K C_f, A_K],   B_cl = [B_r D_K; B_K]
//! (rig states x_r = [q̇; q; I], f = C_f x_r, no feed-through). The aero closes it with the force references
//! of eqs 27-28 on the measured motion, f_ref = q∞ F h(ω) Q_mm(ik) T̂ q (F = (Φ̂_jᵀ)⁺, T̂ = Φ̂_j⁺ Φ_j, h the
//! scalar path: delay, band limit, compensation), written in Rodden's p-k form so the matrix stays real:
//!   ẋ = A(V, k) x,   A(V, k) = A_cl + q∞ B_cl F [Re Q̃ T̂ S_q + (b / (k V)) Im Q̃ T̂ S_q̇],   Q̃ = h Q_mm(ik),
//! S_q, S_q̇ selecting q and q̇ from x. A root s is consistent when k = |Im s| b / V; on the imaginary axis
//! (s = iω, q̇ = iω q) the Rodden term is i Im Q̃ exactly, so the neutral points are exact, as in `path_pk`.
//! At each speed every consistent root is found afresh from the eigenvalues of A(V, k) on a grid of k
//! (no branch is continued: the air moves the rig's low modes by several Hz, and a continued branch jumps
//! onto its neighbour there, which loses the exciter-dominated root that flutters first).

use super::frequency::scalar_response;
use super::linear::{scan_with, Abscissa, Scan, SignalPath, ROUNDOFF_FRACTION, ROUNDOFF_G};
use crate::aero::C64;
use crate::dwt_flutter::Truth;
use crate::equivalence::Equivalence;
use crate::linalg::{eigenvalues, nearest_eigenvalue};
use crate::lti::StateSpace;
use nalgebra::DMatrix;
use rayon::prelude::*;

/// p-k iterations per root, and the relative change in s that counts as converged.
const ITERATIONS: usize = 40;
const REL_TOL: f64 = 1e-9;
/// Converged roots closer than this (relative) are one root.
const MERGE_TOL: f64 = 1e-7;
/// Reduced frequencies (geometric, over the truth's k range) whose eigenvalues start the roots.
const K_GRID: usize = 12;
/// Starts damped more than this (ζ = −Re s / |s|) are not converged: a root that damped at a reduced
/// frequency within half a grid cell of its own is not the loop's first instability, and the rig's coil and
/// controller poles (most of the states, ζ near 1) would otherwise cost most of the time.
const ZETA_SKIP: f64 = 0.5;

/// The coupled loop's matrices: A_cl, B_cl F (states × m), and where q and q̇ sit in the state.
pub struct CoupledLoop<'a> {
    truth: &'a Truth,
    eq: &'a Equivalence,
    path: SignalPath,
    a_cl: DMatrix<f64>,
    b_f: DMatrix<f64>,
    n_modes: usize,
    /// Growth below this fraction of ζω of the rig's least-damped pole is round-off (as `LinearLoop`).
    least_decay_1_s: f64,
}

impl<'a> CoupledLoop<'a> {
    /// `plant`: the rig's voltages → forces on the structure (states [q̇; q; I] over the truth's n modes,
    /// `control::design::force_plant`), `k`: the continuous controller u = K e.
    pub fn new(
        truth: &'a Truth,
        eq: &'a Equivalence,
        path: SignalPath,
        plant: &StateSpace,
        k: &StateSpace,
    ) -> Result<CoupledLoop<'a>, String> {
        let n = eq.n_truth_modes;
        let j = eq.n_points;
        let (nr, nk) = (plant.n_states(), k.n_states());
        if nr != 2 * n + j || plant.n_inputs() != j || plant.n_outputs() != j || k.n_inputs() != j || k.n_outputs() != j
        {
            return Err(format!(
                "the rig has {nr} states, {} inputs and {} outputs and the controller is {}x{}; the loop has {n} modes and {j} points",
                plant.n_inputs(),
                plant.n_outputs(),
                k.n_outputs(),
                k.n_inputs()
            ));
        }
        if plant.d.iter().any(|&x| x != 0.0) {
            return Err("the rig's force output has a feed-through; the coupled loop assumes none".into());
        }
        let (ar, br, cf) = (&plant.a, &plant.b, &plant.c);
        let mut a_cl = DMatrix::zeros(nr + nk, nr + nk);
        a_cl.view_mut((0, 0), (nr, nr)).copy_from(&(ar - br * &k.d * cf));
        a_cl.view_mut((0, nr), (nr, nk)).copy_from(&(br * &k.c));
        a_cl.view_mut((nr, 0), (nk, nr)).copy_from(&(-(&k.b * cf)));
        a_cl.view_mut((nr, nr), (nk, nk)).copy_from(&k.a);
        let mut b_cl = DMatrix::zeros(nr + nk, j);
        b_cl.view_mut((0, 0), (nr, j)).copy_from(&(br * &k.d));
        b_cl.view_mut((nr, 0), (nk, j)).copy_from(&k.b);
        let b_f = b_cl * &eq.force_map;
        let least_decay_1_s = eigenvalues(ar, "the rig's state matrix")
            .map_err(|e| e.to_string())?
            .iter()
            .filter(|p| p.im > 0.0)
            .map(|p| -p.re)
            .fold(f64::INFINITY, f64::min);
        let least_decay_1_s = if least_decay_1_s.is_finite() {
            least_decay_1_s.max(0.0)
        } else {
            0.0
        };
        Ok(CoupledLoop {
            truth,
            eq,
            path,
            a_cl,
            b_f,
            n_modes: n,
            least_decay_1_s,
        })
    }

    pub fn n_states(&self) -> usize {
        self.a_cl.nrows()
    }

    /// A(V, k) of the module docs at the dynamic pressure `q_dyn` (Pa).
    pub fn matrix(&self, v: f64, k: f64, q_dyn: f64) -> DMatrix<f64> {
        let n = self.n_modes;
        let b = self.truth.gaf.b_ref_m;
        let k = k.max(1e-6 * self.truth.spline.k_range().1);
        let h = scalar_response(&self.path, k * v / b);
        let q = self.eq.q_mm(&self.truth.spline.value(k)).map(|z| z * h);
        // m × n gains on q and q̇
        let kq = q.map(|z| z.re) * &self.eq.t;
        let kv = q.map(|z| z.im) * &self.eq.t * (b / (k * v));
        let mut gain = DMatrix::zeros(self.eq.n_aero_modes, self.n_states());
        gain.view_mut((0, 0), (kv.nrows(), n)).copy_from(&kv);
        gain.view_mut((0, n), (kq.nrows(), n)).copy_from(&kq);
        &self.a_cl + &self.b_f * gain * q_dyn
    }

    fn q_dyn(&self, v: f64) -> f64 {
        0.5 * self.truth.reference.density_kg_m3 * v * v
    }

    /// The root of A(V, k) nearest `s` at reduced frequency `k` (upper half-plane): by inverse iteration
    /// from `s` (a few complex solves), the full eigenvalues where that does not settle.
    fn nearest(&self, v: f64, k: f64, q_dyn: f64, s: C64) -> Result<C64, String> {
        let a = self.matrix(v, k, q_dyn);
        if let Some(z) = nearest_eigenvalue(&a, s) {
            return Ok(if z.im < 0.0 { z.conj() } else { z });
        }
        let ev = eigenvalues(&a, "the coupled loop's p-k matrix").map_err(|e| e.to_string())?;
        ev.into_iter()
            .map(|z| if z.im < 0.0 { z.conj() } else { z })
            .min_by(|x, y| (x - s).norm().total_cmp(&(y - s).norm()))
            .ok_or_else(|| "the coupled loop has no states".to_string())
    }

    /// The consistent root from `s0`: g(k) = k − |Im s(k)| b / V = 0 by secant steps on k (the plain
    /// fixed point k ← |Im s| b / V converges only linearly, and on some roots not to 1e-9 in 40 steps),
    /// s(k) the root nearest the last.
    fn converge(&self, v: f64, q_dyn: f64, s0: C64) -> Result<C64, String> {
        let b = self.truth.gaf.b_ref_m;
        let kof = |s: C64| s.im.abs() * b / v;
        let (mut k0, mut s) = (kof(s0), self.nearest(v, kof(s0), q_dyn, s0)?);
        let mut g0 = k0 - kof(s);
        let mut k1 = kof(s);
        for _ in 0..ITERATIONS {
            let next = self.nearest(v, k1, q_dyn, s)?;
            let g1 = k1 - kof(next);
            let done = (next - s).norm() <= REL_TOL * next.norm().max(1e-9) || g1.abs() <= REL_TOL * k1.max(1e-12);
            s = next;
            if done {
                break;
            }
            let step = if (g1 - g0).abs() > 0.0 {
                g1 * (k1 - k0) / (g1 - g0)
            } else {
                g1
            };
            // a secant step to k < 0, or more than 20 times the fixed point's own step, falls back to it
            let k2 = if k1 - step >= 0.0 && step.abs() <= 20.0 * g1.abs() {
                k1 - step
            } else {
                kof(s)
            };
            (k0, g0, k1) = (k1, g1, k2);
        }
        Ok(s)
    }

    /// Every consistent root at `v` (upper half-plane) damped less than ζ = ZETA_SKIP. No branch is
    /// continued from another speed or from the loop without air (the rig's low modes move by several Hz
    /// as the air comes on, and a continued branch jumps onto its neighbour there): the starts are the
    /// eigenvalues of A(V, k) on a grid of k, each kept on the grid point nearest its own reduced
    /// frequency |Im s| b / V (the p-k matching), and each start is converged; starts that land on one
    /// root count once.
    pub fn roots(&self, v: f64) -> Result<Vec<C64>, String> {
        let b = self.truth.gaf.b_ref_m;
        let q = self.q_dyn(v);
        let (k_lo, k_hi) = self.truth.spline.k_range();
        let k_lo = k_lo.max(1e-3 * k_hi);
        let grid: Vec<f64> = (0..K_GRID)
            .map(|i| k_lo * (k_hi / k_lo).powf(i as f64 / (K_GRID - 1) as f64))
            .collect();
        // the grid's eigenvalues and the starts' p-k iterations are independent: over the cores, kept in
        // order, so the merged roots are the same as one after another
        let cells: Vec<Vec<C64>> = grid
            .par_iter()
            .enumerate()
            .map(|(i, &kg)| {
                // the cell of grid point i: geometric midpoints to its neighbours, the ends open
                let lo = if i == 0 { 0.0 } else { (grid[i - 1] * kg).sqrt() };
                let hi = if i + 1 == grid.len() {
                    f64::INFINITY
                } else {
                    (grid[i + 1] * kg).sqrt()
                };
                let ev =
                    eigenvalues(&self.matrix(v, kg, q), "the coupled loop's p-k matrix").map_err(|e| e.to_string())?;
                Ok(ev
                    .into_iter()
                    .filter(|z| z.im >= 0.0)
                    .filter(|z| {
                        let k = z.im * b / v;
                        k >= lo && k < hi
                    })
                    .collect())
            })
            .collect::<Result<_, String>>()?;
        let starts: Vec<C64> = cells
            .into_iter()
            .flatten()
            .filter(|z| -z.re < ZETA_SKIP * z.norm())
            .collect();
        let converged: Vec<C64> = starts
            .par_iter()
            .map(|&s0| self.converge(v, q, s0))
            .collect::<Result<_, String>>()?;
        let mut roots: Vec<C64> = Vec::new();
        for s in converged {
            if !roots.iter().any(|r| (r - s).norm() <= MERGE_TOL * s.norm().max(1e-9)) {
                roots.push(s);
            }
        }
        Ok(roots)
    }

    /// The roots of the loop without air.
    pub fn air_off_roots(&self) -> Result<Vec<C64>, String> {
        Ok(eigenvalues(&self.a_cl, "the force loop")
            .map_err(|e| e.to_string())?
            .into_iter()
            .filter(|z| z.im >= 0.0)
            .collect())
    }

    /// Growth above round-off: ROUNDOFF_FRACTION of the rig's least decay, floored at g = ROUNDOFF_G.
    pub fn grows(&self, s: C64) -> bool {
        s.re > (ROUNDOFF_FRACTION * self.least_decay_1_s).max(0.5 * ROUNDOFF_G * s.im.abs())
    }

    /// The lowest velocity in [v_lo, v_hi] where a consistent root grows: `n` speeds, then bisection to
    /// `rel_tol`.
    pub fn scan(&self, v_lo: f64, v_hi: f64, n: usize, rel_tol: f64) -> Result<Scan, String> {
        let n_states = self.n_states();
        scan_with(v_lo, v_hi, n, rel_tol, |v| {
            let roots = self.roots(v)?;
            let top = roots
                .iter()
                .copied()
                .max_by(|a, b| a.re.total_cmp(&b.re))
                .ok_or("the coupled loop has no states")?;
            // the growing root with the largest real part, else the least stable
            let shown = roots
                .iter()
                .copied()
                .filter(|&s| self.grows(s))
                .max_by(|a, b| a.re.total_cmp(&b.re))
                .unwrap_or(top);
            let grows = self.grows(shown);
            Ok((
                grows,
                Abscissa {
                    velocity_m_s: v,
                    growth_rate_1_s: shown.re,
                    frequency_hz: shown.im.abs() / (2.0 * std::f64::consts::PI),
                    n_states,
                },
            ))
        })
    }
}
