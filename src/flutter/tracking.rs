//! Velocity sweeps of a root problem T(V, s) x = 0 (the p-k method and the state-space model
//! both give one): branches start at the in-vacuo modes, each velocity step refines every branch
//! by Newton from its extrapolated root, and a branch is re-seeded from the full spectrum when
//! Newton fails, jumps, or lands on another branch's root. Branches are told apart by eigenvector
//! correlation (MAC) against their previous eigenvector.

use super::atmosphere::Atmosphere;
use super::error::FlutterError;
use super::roots::{illinois, mac, refine, BracketEnd};
use super::structure::Structure;
use crate::aero::C64;
use nalgebra::{DMatrix, DVector};

pub const NEWTON_TOL: f64 = 1e-11;
pub const NEWTON_MAX_ITERATIONS: usize = 60;

/// A family of nonlinear eigenproblems over velocity.
pub trait RootProblem: Sync {
    /// T(s) and dT/ds at velocity v (m/s) and density ρ (kg/m³).
    fn t(&self, v: f64, rho: f64, s: C64) -> (DMatrix<C64>, DMatrix<C64>);
    /// Every root with Im s ≥ 0 at v and its eigenvector; `hint` is the root the caller looks for
    /// (the p-k method evaluates Q at the hint's reduced frequency).
    fn candidates(&self, v: f64, rho: f64, hint: C64) -> Result<Vec<(C64, DVector<C64>)>, FlutterError>;
    /// Is the reduced frequency of root s inside the tabulated/fitted k range?
    fn k_in_list(&self, v: f64, s: C64) -> bool;
}

/// The |s| below which Newton's closeness tests go absolute: 1e-3 of the highest in-vacuo ω.
pub fn frequency_scale(st: &Structure) -> f64 {
    st.vacuum_omega.iter().cloned().fold(0.0, f64::max).max(1e-6) * 1e-3
}

/// One branch at one velocity.
#[derive(Debug, Clone)]
pub struct Root {
    pub s: C64,
    pub x: DVector<C64>,
    pub converged: bool,
}

/// Every branch's root at every velocity: `roots[b][i]`.
pub struct Sweep {
    pub velocities: Vec<f64>,
    pub densities: Vec<f64>,
    pub roots: Vec<Vec<Root>>,
    pub reseeds: usize,
}

fn upper(s: C64, x: DVector<C64>) -> (C64, DVector<C64>) {
    if s.im < 0.0 {
        (s.conj(), x.map(|v| v.conj()))
    } else {
        (s, x)
    }
}

/// Newton from (s0, x0) at v; the result is kept only when it stays on the branch.
pub fn newton_on_branch(p: &dyn RootProblem, v: f64, rho: f64, s0: C64, x0: &DVector<C64>, scale: f64) -> Option<Root> {
    let t = |s: C64| p.t(v, rho, s);
    let r = refine(&t, s0, x0, NEWTON_TOL, NEWTON_MAX_ITERATIONS)?;
    let (s, x) = upper(r.s, r.x);
    let close = (s - s0).norm() <= 0.25 * s0.norm().max(scale);
    (close && mac(&x, x0) > 0.5).then_some(Root { s, x, converged: true })
}

/// Score of a candidate for a branch: correlation, discounted by distance from the prediction.
fn score(cand: &(C64, DVector<C64>), pred: C64, x_ref: &DVector<C64>, scale: f64) -> f64 {
    mac(&cand.1, x_ref) / (1.0 + (cand.0 - pred).norm() / pred.norm().max(scale))
}

/// Assign candidates to branches greedily by score (each candidate once), then Newton from each.
fn reseed(
    p: &dyn RootProblem,
    v: f64,
    rho: f64,
    preds: &[(C64, DVector<C64>)],
    scale: f64,
) -> Result<Vec<Root>, FlutterError> {
    // p-k candidates differ per branch (Q at each branch's k), so each branch scores its own
    // list; two branches may not take roots closer than 1e-6.
    let cands_per_branch = preds
        .iter()
        .map(|(pred, _)| p.candidates(v, rho, *pred))
        .collect::<Result<Vec<_>, _>>()?;
    let mut pairs = Vec::new();
    for (b, cands) in cands_per_branch.iter().enumerate() {
        for (ci, c) in cands.iter().enumerate() {
            pairs.push((score(c, preds[b].0, &preds[b].1, scale), b, ci));
        }
    }
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut chosen: Vec<Option<(C64, DVector<C64>)>> = vec![None; preds.len()];
    let mut taken: Vec<C64> = Vec::new();
    for (_, b, ci) in pairs {
        if chosen[b].is_some() {
            continue;
        }
        let c = &cands_per_branch[b][ci];
        if taken.iter().any(|t| (t - c.0).norm() <= 1e-6 * c.0.norm().max(scale)) {
            continue;
        }
        taken.push(c.0);
        chosen[b] = Some(c.clone());
    }
    Ok(chosen
        .into_iter()
        .enumerate()
        .map(|(b, c)| {
            let (s0, x0) = c.unwrap_or_else(|| preds[b].clone());
            let t = |s: C64| p.t(v, rho, s);
            match refine(&t, s0, &x0, NEWTON_TOL, NEWTON_MAX_ITERATIONS) {
                Some(r) => {
                    let (s, x) = upper(r.s, r.x);
                    Root { s, x, converged: true }
                }
                None => Root {
                    s: s0,
                    x: x0,
                    converged: false,
                },
            }
        })
        .collect())
}

fn duplicated(roots: &[Root], scale: f64) -> bool {
    for a in 0..roots.len() {
        for b in a + 1..roots.len() {
            let (ra, rb) = (&roots[a], &roots[b]);
            if (ra.s - rb.s).norm() <= 1e-7 * ra.s.norm().max(scale) && mac(&ra.x, &rb.x) > 0.99 {
                return true;
            }
        }
    }
    false
}

/// Sweep the velocities in order (branches one after another: at 10 modes a step is ~10 µs, too
/// little work to share between threads). `progress(i)` is called after velocity i.
pub fn sweep(
    p: &dyn RootProblem,
    st: &Structure,
    velocities: &[f64],
    atm: &Atmosphere,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Sweep, FlutterError> {
    let n = st.n();
    let scale = frequency_scale(st);
    let mut roots: Vec<Vec<Root>> = vec![Vec::with_capacity(velocities.len()); n];
    let mut densities = Vec::with_capacity(velocities.len());
    let mut reseeds = 0;
    for (i, &v) in velocities.iter().enumerate() {
        let rho = atm.density_kg_m3(v);
        densities.push(rho);
        let preds: Vec<(C64, DVector<C64>)> = (0..n)
            .map(|b| {
                if i == 0 {
                    let w = st.vacuum_omega[b];
                    let x = st.vacuum_shapes.column(b).map(C64::from);
                    (C64::new(0.0, w), x)
                } else {
                    let last = &roots[b][i - 1];
                    let s = if i >= 2 {
                        let prev = &roots[b][i - 2];
                        let f = (v - velocities[i - 1]) / (velocities[i - 1] - velocities[i - 2]);
                        last.s + (last.s - prev.s) * f
                    } else {
                        last.s
                    };
                    (s, last.x.clone())
                }
            })
            .collect();
        // a reseed depends only on (v, preds): the one made for a failed step serves a duplicate check too
        let mut fresh: Option<Vec<Root>> = None;
        let mut now: Vec<Root> = if i == 0 {
            let r = reseed(p, v, rho, &preds, scale)?;
            fresh = Some(r.clone());
            r
        } else {
            let stepped: Vec<Option<Root>> = preds
                .iter()
                .map(|(s, x)| newton_on_branch(p, v, rho, *s, x, scale))
                .collect();
            if stepped.iter().all(|r| r.is_some()) {
                stepped.into_iter().map(|r| r.unwrap()).collect()
            } else {
                reseeds += 1;
                let f = reseed(p, v, rho, &preds, scale)?;
                let merged = stepped
                    .into_iter()
                    .zip(&f)
                    .map(|(r, f)| r.unwrap_or_else(|| f.clone()))
                    .collect();
                fresh = Some(f);
                merged
            }
        };
        if duplicated(&now, scale) {
            reseeds += 1;
            now = match fresh {
                Some(f) => f,
                None => reseed(p, v, rho, &preds, scale)?,
            };
        }
        for (b, r) in now.into_iter().enumerate() {
            roots[b].push(r);
        }
        progress(i);
    }
    Ok(Sweep {
        velocities: velocities.to_vec(),
        densities,
        roots,
        reseeds,
    })
}

/// The velocity in [va, vb] where the branch's Re s crosses zero (Illinois regula falsi, each
/// evaluation a Newton solve continued from the nearer end).
pub fn refine_crossing(
    p: &dyn RootProblem,
    atm: &Atmosphere,
    (va, ra): (f64, &Root),
    (vb, rb): (f64, &Root),
    scale: f64,
) -> Option<(f64, Root)> {
    let end = |x: f64, r: &Root| BracketEnd {
        x,
        f: r.s.re,
        state: r.clone(),
    };
    illinois(end(va, ra), end(vb, rb), |v, lo, hi| {
        let t = (v - lo.x) / (hi.x - lo.x);
        let from = if t < 0.5 { &lo.state } else { &hi.state };
        let pred = lo.state.s + (hi.state.s - lo.state.s) * t;
        let r = newton_on_branch(p, v, atm.density_kg_m3(v), pred, &from.x, scale)?;
        let at_zero = r.s.re.abs() <= 1e-13 * r.s.norm().max(scale);
        Some((r.s.re, r, at_zero))
    })
}
