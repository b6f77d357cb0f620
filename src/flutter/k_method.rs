//! The k method (V-g method): harmonic motion at reduced frequency k with an artificial structural
//! damping g, [−ω² M + iω C + (1 + ig) K − ½ρV² Q(ik)] x = 0 with V = ωb/k, i.e. the eigenproblem
//!   K⁻¹ (M − i C/ω + (ρ b² / 2k²) Q(ik)) x = λ x,   λ = (1 + ig)/ω²,
//! solved per branch on a k grid from the largest tabulated k down (V grows). The viscous damping
//! makes A depend on ω; each branch iterates ω to its own root. g crossing zero from below is
//! flutter (g is the damping the structure would have to lack for harmonic motion).
//!
//! Branches are continued one k after another; when two of them land on the same root (close or
//! coalescing modes), the roots are re-assigned greedily by score (eigenvector correlation with
//! the branch's previous root, discounted by eigenvalue distance) with each root taken once.

use super::error::{invalid, numerical, FlutterError};
use super::gaf_spline::GafSpline;
use super::result::{Branch, Crossing, CrossingKind, VgPoint};
use super::roots::{illinois, mac, null_vector, refine, BracketEnd};
use super::structure::Structure;
use crate::aero::C64;
use crate::linalg::complex_eigenvalues;
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

pub struct KMethod<'a> {
    pub st: &'a Structure,
    pub gaf: &'a GafSpline,
    pub b_ref_m: f64,
    pub density_kg_m3: f64,
    kinv: DMatrix<f64>,
}

/// V-g tables, refined crossings, and warnings of a k sweep.
pub type Analysis = (Vec<Branch>, Vec<Crossing>, Vec<String>);

/// One branch at one k.
#[derive(Debug, Clone)]
pub struct KRoot {
    pub k: f64,
    pub omega: f64,
    pub g: f64,
    pub lambda: C64,
    pub x: DVector<C64>,
    pub converged: bool,
    /// The branch has no root of its own here (its root left the harmonic range, Re λ ≤ 0, or
    /// merged into another branch's): the branch ends at the previous k.
    pub ended: bool,
}

impl<'a> KMethod<'a> {
    pub fn new(st: &'a Structure, gaf: &'a GafSpline, b_ref_m: f64, density_kg_m3: f64) -> Result<Self, FlutterError> {
        let kinv = st.k.clone().try_inverse().ok_or_else(|| {
            invalid(
                "structure.stiffness",
                "matrix",
                "the k method needs an invertible stiffness (no rigid-body modes)",
            )
        })?;
        Ok(KMethod {
            st,
            gaf,
            b_ref_m,
            density_kg_m3,
            kinv,
        })
    }

    fn a_matrix(&self, k: f64, omega: f64) -> DMatrix<C64> {
        let q = self.gaf.value(k);
        let f = self.density_kg_m3 * self.b_ref_m * self.b_ref_m / (2.0 * k * k);
        let inner = self.st.m.map(C64::from) - self.st.c.map(|c| C64::new(0.0, c / omega)) + q * C64::from(f);
        self.kinv.map(C64::from) * inner
    }

    /// The branch's root at k, iterating ω from `from`.
    pub fn solve(&self, k: f64, from: &KRoot) -> Result<KRoot, FlutterError> {
        let n = self.st.n();
        let (mut omega, mut lam, mut x) = (from.omega, from.lambda, from.x.clone());
        let mut converged = false;
        for _ in 0..60 {
            let a = self.a_matrix(k, omega);
            let t = |l: C64| {
                let mut m = a.clone();
                for i in 0..n {
                    m[(i, i)] -= l;
                }
                (m, -DMatrix::<C64>::identity(n, n))
            };
            let stepped = refine(&t, lam, &x, 1e-12, 40)
                .filter(|r| mac(&r.x, &x) > 0.5 && (r.s - lam).norm() < 0.25 * lam.norm())
                .map(|r| (r.s, r.x));
            let (l_new, x_new) = match stepped {
                Some(v) => v,
                None => match self.best_candidate(&a, lam, &x).map_err(|e| at_k(e, k))? {
                    Some(v) => v,
                    None => break,
                },
            };
            if l_new.re.is_nan() || l_new.re <= 0.0 {
                break;
            }
            let w_new = 1.0 / l_new.re.sqrt();
            let dw = (w_new - omega).abs();
            omega = w_new;
            lam = l_new;
            x = x_new;
            if dw <= 1e-11 * omega {
                converged = true;
                break;
            }
        }
        Ok(KRoot {
            k,
            omega,
            g: lam.im / lam.re,
            lambda: lam,
            x,
            converged,
            ended: false,
        })
    }

    /// Every eigenpair of A with Re λ > 0 (a harmonic root needs ω² = 1/Re λ > 0).
    fn candidates(&self, a: &DMatrix<C64>) -> Result<Vec<(C64, DVector<C64>)>, crate::linalg::EigenError> {
        let n = a.nrows();
        let eig = complex_eigenvalues(a, "k-method matrix K⁻¹(M − iC/ω + ρb²Q/2k²)")?;
        Ok(eig
            .into_iter()
            .filter(|l| l.re > 0.0)
            .filter_map(|l| {
                let mut m = a.clone();
                for i in 0..n {
                    m[(i, i)] -= l;
                }
                null_vector(&m).map(|v| (l, v))
            })
            .collect())
    }

    fn best_candidate(
        &self,
        a: &DMatrix<C64>,
        lam: C64,
        x: &DVector<C64>,
    ) -> Result<Option<(C64, DVector<C64>)>, crate::linalg::EigenError> {
        Ok(self
            .candidates(a)?
            .into_iter()
            .max_by(|p, q| score(p, lam, x).total_cmp(&score(q, lam, x))))
    }

    /// Branches from the in-vacuo modes over a decreasing k grid.
    pub fn sweep(&self, k_grid: &[f64]) -> Result<Vec<Vec<KRoot>>, FlutterError> {
        let n = self.st.n();
        let mut prev: Vec<KRoot> = (0..n)
            .map(|b| {
                let w = self.st.vacuum_omega[b].max(1e-9);
                KRoot {
                    k: k_grid[0],
                    omega: w,
                    g: 0.0,
                    lambda: C64::from(1.0 / (w * w)),
                    x: self.st.vacuum_shapes.column(b).map(C64::from),
                    converged: true,
                    ended: false,
                }
            })
            .collect();
        let mut out: Vec<Vec<KRoot>> = vec![Vec::with_capacity(k_grid.len()); n];
        for &k in k_grid {
            let now = self.step(k, &prev)?;
            for (b, r) in now.iter().enumerate() {
                out[b].push(r.clone());
            }
            prev = now;
        }
        Ok(out)
    }

    /// Every live branch at k, continued from `prev`; each root belongs to one branch only.
    fn step(&self, k: f64, prev: &[KRoot]) -> Result<Vec<KRoot>, FlutterError> {
        let now = prev
            .iter()
            .map(|p| if p.ended { Ok(p.clone()) } else { self.solve(k, p) })
            .collect::<Result<Vec<_>, _>>()?;
        let live: Vec<&KRoot> = now.iter().filter(|r| !r.ended).collect();
        if !has_duplicates(&live) {
            return Ok(now);
        }
        self.reassign(k, prev, now)
    }

    /// Greedy assignment by score with exclusivity: every (branch, candidate) pair is scored
    /// against the branch's previous root; the best pair whose converged root is not already
    /// another branch's is taken, until every branch has one. Candidates come from A at each
    /// branch's previous ω, so the same root appears in several lists; exclusivity is checked on
    /// the converged roots, which are exact.
    fn reassign(&self, k: f64, prev: &[KRoot], now: Vec<KRoot>) -> Result<Vec<KRoot>, FlutterError> {
        let mut pairs: Vec<(f64, usize, C64, DVector<C64>)> = Vec::new();
        for (b, p) in prev.iter().enumerate().filter(|(_, p)| !p.ended) {
            let a = self.a_matrix(k, p.omega);
            for c in self.candidates(&a).map_err(|e| at_k(e, k))? {
                pairs.push((score(&c, p.lambda, &p.x), b, c.0, c.1));
            }
        }
        pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
        let mut chosen: Vec<Option<KRoot>> = vec![None; prev.len()];
        for (_, b, lam, x) in pairs {
            if chosen[b].is_some() {
                continue;
            }
            let start = KRoot {
                k,
                omega: 1.0 / lam.re.sqrt(),
                g: lam.im / lam.re,
                lambda: lam,
                x,
                converged: false,
                ended: false,
            };
            let r = self.solve(k, &start)?;
            if !r.converged || chosen.iter().flatten().any(|o| same_root(o, &r)) {
                continue;
            }
            chosen[b] = Some(r);
        }
        // a branch left without a root of its own ends (an ended branch keeps its last root)
        Ok(chosen
            .into_iter()
            .zip(now)
            .zip(prev)
            .map(|((c, r), p)| match c {
                Some(c) => c,
                None if r.ended => r,
                None => KRoot {
                    ended: true,
                    converged: false,
                    ..p.clone()
                },
            })
            .collect())
    }

    pub fn point(&self, r: &KRoot) -> VgPoint {
        let v = r.omega * self.b_ref_m / r.k;
        VgPoint {
            velocity_m_s: v,
            frequency_hz: r.omega / (2.0 * PI),
            reduced_frequency: r.k,
            damping_g: Some(r.g),
            real_part_1_s: -0.5 * r.g * r.omega,
            density_kg_m3: self.density_kg_m3,
            converged: r.converged,
            k_in_list: self.gaf.in_range(r.k),
        }
    }

    /// Refine g = 0 between two k of a branch (Illinois regula falsi on k).
    pub fn refine_crossing(&self, a: &KRoot, b: &KRoot) -> Result<Option<KRoot>, FlutterError> {
        let mut failure = None;
        let end = |r: &KRoot| BracketEnd {
            x: r.k,
            f: r.g,
            state: r.clone(),
        };
        let found = illinois(end(a), end(b), |k, lo, hi| {
            let from = if (k - lo.x).abs() < (k - hi.x).abs() {
                &lo.state
            } else {
                &hi.state
            };
            match self.solve(k, from) {
                Ok(r) => r.converged.then(|| (r.g, r.clone(), r.g.abs() < 1e-13)),
                Err(e) => {
                    failure = Some(e);
                    None
                }
            }
        });
        match failure {
            Some(e) => Err(e),
            None => Ok(found.map(|(_, r)| r)),
        }
    }

    /// Tables, crossings, and warnings for sign changes that could not be refined.
    pub fn analyse(&self, roots: &[Vec<KRoot>]) -> Result<Analysis, FlutterError> {
        let branches = roots
            .iter()
            .enumerate()
            .map(|(b, rs)| Branch {
                mode: b + 1,
                vacuum_frequency_hz: self.st.vacuum_omega[b] / (2.0 * PI),
                points: rs.iter().filter(|r| !r.ended).map(|r| self.point(r)).collect(),
                aero_free: false,
            })
            .collect();
        let mut crossings = Vec::new();
        let mut warnings = Vec::new();
        for (b, rs) in roots.iter().enumerate() {
            if let Some(i) = rs.iter().position(|r| r.ended) {
                let last = match rs[..i].iter().rposition(|r| r.converged) {
                    Some(j) => format!("{:.4}", rs[j].k),
                    None => "the largest k".to_string(),
                };
                warnings.push(format!(
                    "k: the branch of mode {} ends at k = {last}: below it no harmonic root (Re λ > 0) is left that \
                     another branch does not follow; its V-g rows stop there",
                    b + 1
                ));
            }
        }
        for (b, rs) in roots.iter().enumerate() {
            for i in 0..rs.len().saturating_sub(1) {
                let (ra, rb) = (&rs[i], &rs[i + 1]);
                if !(ra.converged && rb.converged) || (ra.g < 0.0) == (rb.g < 0.0) {
                    continue;
                }
                let Some(r) = self.refine_crossing(ra, rb)? else {
                    warnings.push(format!(
                        "k: branch of mode {}: g changes sign between k = {:.4} and {:.4} but the crossing could not be \
                         refined; raise flutter.k_points",
                        b + 1,
                        ra.k,
                        rb.k
                    ));
                    continue;
                };
                let v = r.omega * self.b_ref_m / r.k;
                let nearest = (0..roots.len())
                    .filter(|&o| o != b && !roots[o][i].ended)
                    .map(|o| (o, (roots[o][i].omega - r.omega).abs()))
                    .min_by(|p, q| p.1.total_cmp(&q.1))
                    .map(|(o, _)| o + 1);
                crossings.push(Crossing {
                    mode: b + 1,
                    kind: CrossingKind::Flutter,
                    becomes_unstable: ra.g < 0.0,
                    velocity_m_s: v,
                    frequency_hz: r.omega / (2.0 * PI),
                    reduced_frequency: r.k,
                    density_kg_m3: self.density_kg_m3,
                    altitude_m: None,
                    participation: self.st.participation(&r.x),
                    nearest_branch_mode: nearest,
                    k_in_list: self.gaf.in_range(r.k),
                });
            }
        }
        crossings.sort_by(|a, b| a.velocity_m_s.total_cmp(&b.velocity_m_s));
        Ok((branches, crossings, warnings))
    }
}

fn at_k(e: crate::linalg::EigenError, k: f64) -> FlutterError {
    numerical(format!("k method at k = {k}"), e.to_string())
}

/// Correlation with the branch's eigenvector, discounted by distance from its eigenvalue.
fn score(c: &(C64, DVector<C64>), lam: C64, x: &DVector<C64>) -> f64 {
    mac(&c.1, x) / (1.0 + (c.0 - lam).norm() / lam.norm())
}

/// Two converged roots are one when eigenvalue and eigenvector agree (distinct roots of close
/// modes differ far more than the 1e-11 the ω iteration converges to).
fn same_root(a: &KRoot, b: &KRoot) -> bool {
    (a.lambda - b.lambda).norm() <= 1e-7 * a.lambda.norm() && mac(&a.x, &b.x) > 0.99
}

fn has_duplicates(roots: &[&KRoot]) -> bool {
    (0..roots.len()).any(|a| (a + 1..roots.len()).any(|b| same_root(roots[a], roots[b])))
}
