//! From a velocity sweep to the V-g / V-f tables and the refined damping crossings.

use super::atmosphere::Atmosphere;
use super::error::FlutterError;
use super::result::{Branch, Crossing, CrossingKind, VgPoint};
use super::roots::null_vector;
use super::structure::Structure;
use super::tracking::{frequency_scale, refine_crossing, Root, RootProblem, Sweep};
use crate::aero::C64;
use crate::linalg::eigenvalues;
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// Frequencies below this fraction of the highest in-vacuo frequency count as a real root.
const REAL_ROOT_FRACTION: f64 = 1e-7;

/// Damping g below this fraction of the least-damped mode's structural g (2ζ) is round-off, not an onset ...
pub const ROUNDOFF_FRACTION: f64 = 1e-3;
/// ... and below this g whatever the structure's damping (an undamped structure's neutral modes).
pub const ROUNDOFF_G: f64 = 1e-9;

/// Structural g (2ζ) below which a mode counts as undamped.
const UNDAMPED_G: f64 = 1e-4;

/// The structural damping g_j = c_jj / (m_jj ω_j) (= 2ζ_j) of each in-vacuo mode.
pub fn structural_g(st: &Structure) -> Vec<f64> {
    (0..st.n())
        .map(|j| {
            let w = st.vacuum_omega[j];
            if w > 0.0 {
                st.c[(j, j)] / (st.m[(j, j)] * w)
            } else {
                0.0
            }
        })
        .collect()
}

/// |g| a sign change must reach (summed over its two sides) to count as a crossing: a sign change of a root
/// whose damping stays within round-off of zero is no flutter.
pub fn roundoff_g(st: &Structure) -> f64 {
    let least = structural_g(st).into_iter().fold(f64::INFINITY, f64::min);
    let least = if least.is_finite() { least.max(0.0) } else { 0.0 };
    (ROUNDOFF_FRACTION * least).max(ROUNDOFF_G)
}

/// A warning when some mode has (almost) no structural damping: its onset is then where round-off changes sign.
pub fn undamped_warning(st: &Structure) -> Option<String> {
    let undamped: Vec<String> = structural_g(st)
        .iter()
        .enumerate()
        .filter(|(_, g)| **g < UNDAMPED_G)
        .map(|(j, _)| (j + 1).to_string())
        .collect();
    (!undamped.is_empty()).then(|| {
        format!(
            "the structure is undamped (ζ < {:.0e}) in mode(s) {}: where the air does not damp such a mode its growth rate is round-off and an onset on it is ill-defined (sign changes of g below {:.0e} are not counted); give the structure its damping (fe.damping_ratio, e.g. 0.01)",
            0.5 * UNDAMPED_G,
            undamped.join(", "),
            ROUNDOFF_G
        )
    })
}

pub fn real_root_scale(st: &Structure) -> f64 {
    st.vacuum_omega.iter().cloned().fold(0.0, f64::max).max(1e-6) * REAL_ROOT_FRACTION
}

pub fn vg_point(v: f64, rho: f64, r: &Root, b_ref_m: f64, k_in_list: bool, real_scale: f64) -> VgPoint {
    let (sigma, w) = (r.s.re, r.s.im);
    let oscillatory = w > real_scale;
    VgPoint {
        velocity_m_s: v,
        frequency_hz: if oscillatory { w / (2.0 * PI) } else { 0.0 },
        reduced_frequency: if oscillatory { w * b_ref_m / v } else { 0.0 },
        damping_g: oscillatory.then(|| 2.0 * sigma / w),
        real_part_1_s: sigma,
        density_kg_m3: rho,
        converged: r.converged,
        k_in_list,
    }
}

/// The V-g tables of a sweep.
pub fn branches(p: &dyn RootProblem, st: &Structure, sw: &Sweep, b_ref_m: f64) -> Vec<Branch> {
    let rs = real_root_scale(st);
    sw.roots
        .iter()
        .enumerate()
        .map(|(b, roots)| Branch {
            mode: b + 1,
            vacuum_frequency_hz: st.vacuum_omega[b] / (2.0 * PI),
            points: roots
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    let v = sw.velocities[i];
                    vg_point(v, sw.densities[i], r, b_ref_m, p.k_in_list(v, r.s), rs)
                })
                .collect(),
            aero_free: false,
        })
        .collect()
}

/// Every sign change of Re s along every branch, refined; with mechanism data.
pub fn crossings(
    p: &dyn RootProblem,
    st: &Structure,
    atm: &Atmosphere,
    sw: &Sweep,
    b_ref_m: f64,
    warnings: &mut Vec<String>,
) -> Vec<Crossing> {
    let rs = real_root_scale(st);
    let newton_scale = frequency_scale(st);
    let mut out = Vec::new();
    for (b, roots) in sw.roots.iter().enumerate() {
        for i in 0..roots.len().saturating_sub(1) {
            let (ra, rb) = (&roots[i], &roots[i + 1]);
            if !(ra.converged && rb.converged) || (ra.s.re < 0.0) == (rb.s.re < 0.0) {
                continue;
            }
            let (va, vb) = (sw.velocities[i], sw.velocities[i + 1]);
            let Some((v, r)) = refine_crossing(p, atm, (va, ra), (vb, rb), newton_scale) else {
                warnings.push(format!(
                    "branch of mode {}: the damping changes sign between {va:.3} and {vb:.3} m/s but the crossing \
                     could not be refined (roots too close together); use more velocities",
                    b + 1
                ));
                continue;
            };
            let t = (v - va) / (vb - va);
            let nearest = (0..sw.roots.len())
                .filter(|&o| o != b)
                .map(|o| {
                    let w = sw.roots[o][i].s.im * (1.0 - t) + sw.roots[o][i + 1].s.im * t;
                    (o, (w - r.s.im).abs())
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(o, _)| o + 1);
            let oscillatory = r.s.im > rs;
            out.push(Crossing {
                mode: b + 1,
                kind: if oscillatory {
                    CrossingKind::Flutter
                } else {
                    CrossingKind::Divergence
                },
                becomes_unstable: ra.s.re < 0.0,
                velocity_m_s: v,
                frequency_hz: if oscillatory { r.s.im / (2.0 * PI) } else { 0.0 },
                reduced_frequency: if oscillatory { r.s.im * b_ref_m / v } else { 0.0 },
                density_kg_m3: atm.density_kg_m3(v),
                altitude_m: atm.altitude_m(v),
                participation: st.participation(&r.x),
                nearest_branch_mode: nearest,
                k_in_list: p.k_in_list(v, r.s),
            });
        }
    }
    out.sort_by(|a, b| a.velocity_m_s.total_cmp(&b.velocity_m_s));
    out
}

/// Drop the crossings whose branch's damping stays within round-off of zero on both sides of the sign
/// change (|g_a| + |g_b| ≤ `roundoff_g`, g = 2 Re s/|Im s|, a real root scaled by the lowest in-vacuo ω):
/// growth that is round-off on an undamped mode is not flutter. Warns for what it dropped (the commands say
/// `undamped_warning` once for the structure).
pub fn drop_roundoff(st: &Structure, br: &[Branch], cr: &mut Vec<Crossing>, warnings: &mut Vec<String>) {
    let g_tol = roundoff_g(st);
    let w_min = st
        .vacuum_omega
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min)
        .max(real_root_scale(st));
    let g_of = |p: &VgPoint| 2.0 * p.real_part_1_s / (2.0 * PI * p.frequency_hz).max(w_min);
    let before = cr.len();
    cr.retain(|c| {
        let Some(b) = br.iter().find(|b| b.mode == c.mode) else {
            return true;
        };
        let pts = &b.points;
        let Some(i) = (0..pts.len().saturating_sub(1))
            .find(|&i| pts[i].velocity_m_s <= c.velocity_m_s && c.velocity_m_s <= pts[i + 1].velocity_m_s)
        else {
            return true;
        };
        g_of(&pts[i]).abs() + g_of(&pts[i + 1]).abs() > g_tol
    });
    let dropped = before - cr.len();
    if dropped > 0 {
        warnings.push(format!(
            "{dropped} sign change(s) of a branch's damping within round-off of zero (|g| ≤ {g_tol:.1e} on both sides) are not counted as onsets"
        ));
    }
}

/// Static divergence: the lowest q∞ > 0 with (K − q∞ A0) x = 0, and its velocity.
pub fn divergence(
    st: &Structure,
    a0: &DMatrix<f64>,
    atm: &Atmosphere,
) -> Result<Option<super::result::Divergence>, FlutterError> {
    let Some(kinv) = st.k.clone().try_inverse() else {
        return Ok(None);
    };
    let mu = eigenvalues(&(&kinv * a0), "divergence matrix K⁻¹ A0")?;
    let scale = mu.iter().map(|m| m.norm()).fold(0.0, f64::max);
    let best = mu
        .iter()
        .filter(|m| m.re > 1e-12 * scale && m.im.abs() <= 1e-9 * m.norm())
        .map(|m| m.re)
        .fold(0.0, f64::max);
    if best <= 0.0 {
        return Ok(None);
    }
    let q = 1.0 / best;
    let t = (&st.k - a0 * q).map(C64::from);
    let participation = null_vector(&t).map(|x| st.participation(&x)).unwrap_or_default();
    let velocity_m_s = match *atm {
        Atmosphere::Fixed { density_kg_m3 } => Some((2.0 * q / density_kg_m3).sqrt()),
        Atmosphere::Matched { .. } => {
            // ½ ρ(V) V² grows with V along the matched line (lower and denser): bisect
            let (mut lo, mut hi) = atm.velocity_limits_m_s();
            let qd = |v: f64| 0.5 * atm.density_kg_m3(v) * v * v;
            if q < qd(lo) || q > qd(hi) {
                None
            } else {
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if qd(mid) < q {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                Some(0.5 * (lo + hi))
            }
        }
    };
    Ok(Some(super::result::Divergence {
        dynamic_pressure_pa: q,
        velocity_m_s,
        participation,
    }))
}
