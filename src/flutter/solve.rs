//! One flutter run: every requested method at every requested Mach number, from plain data
//! (structural matrices, the GAF set, its RFA fits) to a serialisable report.

use super::aero_free::{aero_free_modes, classify, AeroFreeMode};
use super::atmosphere::Atmosphere;
use super::crossings::{branches, crossings, divergence};
use super::error::{invalid, FlutterError};
use super::gaf_spline::GafSpline;
use super::k_method::KMethod;
use super::pk::PkProblem;
use super::result::{first_flutter, Method, MethodResult, FLUTTER_FORMAT};
use super::state_space::StateSpaceProblem;
use super::structure::{StructuralMatrices, Structure};
use super::tracking::{sweep, RootProblem};
use crate::aero::rfa::RfaSet;
use crate::aero::GafSet;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// How density is chosen (the atmosphere of each Mach number follows from it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DensitySpec {
    Fixed(f64),
    /// ISA matched point at each Mach number.
    Matched,
    /// A fixed density per Mach number, as wind-tunnel test points come; every analysed Mach
    /// number needs one.
    PerMach(Vec<MachDensity>),
}

/// The test density of one Mach number.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MachDensity {
    pub mach: f64,
    pub density_kg_m3: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlutterSettings {
    pub density: DensitySpec,
    /// Increasing velocities (m/s), > 0.
    pub velocities_m_s: Vec<f64>,
    /// Mach numbers of the GAF set to analyse.
    pub mach: Vec<f64>,
    pub methods: Vec<Method>,
    /// Points of the k method's k grid.
    pub k_points: usize,
    /// Pure delay on the aerodynamic forces, Q(ik) e^{−iωτ} (s): a DWT loop's measurement-to-force delay.
    /// p-k only; 0 for a flight vehicle.
    #[serde(default)]
    pub delay_s: f64,
}

/// What the flutter stage reads.
pub struct FlutterInput<'a> {
    pub structure: &'a StructuralMatrices,
    pub gaf: &'a GafSet,
    /// Needed for `Method::StateSpace`.
    pub rfa: Option<&'a RfaSet>,
    pub settings: &'a FlutterSettings,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlutterReport {
    pub format: String,
    pub b_ref_m: f64,
    pub n_modes: usize,
    pub vacuum_frequencies_hz: Vec<f64>,
    pub gaf_method: String,
    pub results: Vec<MethodResult>,
}

impl FlutterSettings {
    pub fn validate(&self) -> Result<(), FlutterError> {
        let v = &self.velocities_m_s;
        if v.len() < 2 {
            return Err(invalid(
                "flutter.n_velocities",
                v.len(),
                "a sweep needs at least 2 velocities (give velocity_range_m_s = [start, end] with end > start)",
            ));
        }
        if let Some(x) = v.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
            return Err(invalid(
                "flutter.velocity_range_m_s",
                x,
                "velocities must be finite and > 0",
            ));
        }
        if v.windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(invalid(
                "flutter.velocity_range_m_s",
                format!("[{}, {}]", v[0], v[v.len() - 1]),
                "the range is empty: end must be above start",
            ));
        }
        match &self.density {
            DensitySpec::Fixed(rho) => {
                if !(rho.is_finite() && *rho > 0.0) {
                    return Err(invalid("flutter.density_kg_m3", rho, "must be finite and > 0"));
                }
            }
            DensitySpec::Matched => {}
            DensitySpec::PerMach(list) => {
                for (i, c) in list.iter().enumerate() {
                    if !(c.density_kg_m3.is_finite() && c.density_kg_m3 > 0.0) {
                        return Err(invalid(
                            format!("flutter.conditions[{}].density_kg_m3", i + 1),
                            c.density_kg_m3,
                            "must be finite and > 0",
                        ));
                    }
                }
                for m in &self.mach {
                    self.atmosphere(*m)?;
                }
            }
        }
        if self.methods.is_empty() {
            return Err(invalid(
                "flutter.methods",
                "[]",
                "name at least one of \"pk\", \"k\", \"state_space\"",
            ));
        }
        if !(self.delay_s.is_finite() && self.delay_s >= 0.0) {
            return Err(invalid("loop.delay_s", self.delay_s, "must be finite and >= 0"));
        }
        if self.delay_s > 0.0 && self.methods.iter().any(|m| *m != Method::Pk) {
            return Err(invalid(
                "flutter.methods",
                format!("{:?}", self.methods.iter().map(|m| m.name()).collect::<Vec<_>>()),
                "a delayed loop is solved by p-k only",
            ));
        }
        if self.k_points < 2 {
            return Err(invalid("flutter.k_points", self.k_points, "must be >= 2"));
        }
        Ok(())
    }

    /// The atmosphere of one Mach number; an error when a per-Mach list has no entry for it.
    pub fn atmosphere(&self, mach: f64) -> Result<Atmosphere, FlutterError> {
        match &self.density {
            DensitySpec::Fixed(density_kg_m3) => Ok(Atmosphere::Fixed {
                density_kg_m3: *density_kg_m3,
            }),
            DensitySpec::Matched => Ok(Atmosphere::Matched { mach }),
            DensitySpec::PerMach(list) => list
                .iter()
                .find(|c| (c.mach - mach).abs() < 1e-12)
                .map(|c| Atmosphere::Fixed {
                    density_kg_m3: c.density_kg_m3,
                })
                .ok_or_else(|| {
                    invalid(
                        "flutter.mach",
                        mach,
                        format!(
                            "no test density for this Mach number: give one in flutter.conditions (Mach numbers {:?})",
                            list.iter().map(|c| c.mach).collect::<Vec<_>>()
                        ),
                    )
                }),
        }
    }
}

/// Run every method at every Mach number. `progress(label, done, total)` reports velocity steps.
pub fn solve(
    input: &FlutterInput,
    progress: &(dyn Fn(&str, usize, usize) + Sync),
) -> Result<FlutterReport, FlutterError> {
    let set = input.settings;
    set.validate()?;
    input
        .gaf
        .validate()
        .map_err(|e| invalid("aero", "GAF set", e.to_string()))?;
    let n = input.gaf.n_modes;
    if input.structure.n() != n {
        return Err(invalid(
            "structure",
            format!("{} modes", input.structure.n()),
            format!("the GAF set has {n} modes; the structure must match"),
        ));
    }
    let st = input.structure.build()?;
    let b = input.gaf.b_ref_m;
    let mut results = Vec::new();
    for &mach in &set.mach {
        let Some(mi) = input.gaf.mach.iter().position(|m| (m - mach).abs() < 1e-12) else {
            return Err(invalid(
                "flutter.mach",
                mach,
                format!("not in the GAF set's Mach list {:?} (aero.mach)", input.gaf.mach),
            ));
        };
        let atm = set.atmosphere(mach)?;
        let v = &set.velocities_m_s;
        atm.check(v[0], v[v.len() - 1])?;
        let q: Vec<_> = (0..input.gaf.k.len()).map(|i| input.gaf.q_matrix(mi, i)).collect();
        let spline = GafSpline::new(&input.gaf.k, &q)?;
        let free = aero_free_modes(&st, &q);
        for &method in &set.methods {
            let label = format!("{} M {mach}", method.name());
            let t0 = Instant::now();
            let mut r = match method {
                Method::Pk => {
                    let mut p = PkProblem::new(&st, &spline, b);
                    p.delay_s = set.delay_s;
                    let a0 = spline.eval(0.0).0.map(|z| z.re);
                    let mut res = velocity_sweep(&p, &st, &atm, set, b, method, mach, &free, &label, progress)?;
                    res.divergence = divergence(&st, &a0, &atm)?;
                    if spline.k_range().0 > 0.0 {
                        res.warnings.push(format!(
                            "the k list starts at {} > 0: Q(0) for divergence is extrapolated; add k = 0 to aero.reduced_frequencies",
                            spline.k_range().0
                        ));
                    }
                    res
                }
                Method::StateSpace => {
                    let Some(rfa) = input.rfa else {
                        return Err(invalid("flutter.methods", "state_space", "needs the RFA of [aero.rfa]"));
                    };
                    let fit = &rfa
                        .fits
                        .iter()
                        .find(|f| (f.mach - mach).abs() < 1e-12)
                        .ok_or_else(|| invalid("flutter.mach", mach, "the RFA set has no fit at this Mach number"))?
                        .minimum_state;
                    let p = StateSpaceProblem::new(&st, fit, b, spline.k_range().1);
                    let a0 = p.a0().clone();
                    let mut res = velocity_sweep(&p, &st, &atm, set, b, method, mach, &free, &label, progress)?;
                    res.divergence = divergence(&st, &a0, &atm)?;
                    res
                }
                Method::K => k_sweep(&st, &spline, b, &atm, set, mach, &free)?,
            };
            r.solve_time_s = t0.elapsed().as_secs_f64();
            results.push(r);
        }
    }
    Ok(FlutterReport {
        format: FLUTTER_FORMAT.into(),
        b_ref_m: b,
        n_modes: n,
        vacuum_frequencies_hz: st
            .vacuum_omega
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect(),
        gaf_method: input.gaf.method.clone(),
        results,
    })
}

#[allow(clippy::too_many_arguments)]
fn velocity_sweep(
    p: &dyn RootProblem,
    st: &Structure,
    atm: &Atmosphere,
    set: &FlutterSettings,
    b: f64,
    method: Method,
    mach: f64,
    free: &[AeroFreeMode],
    label: &str,
    progress: &(dyn Fn(&str, usize, usize) + Sync),
) -> Result<MethodResult, FlutterError> {
    let v = &set.velocities_m_s;
    let total = v.len();
    let sw = sweep(p, st, v, atm, &|i| progress(label, i + 1, total))?;
    let mut warnings = Vec::new();
    let mut br = branches(p, st, &sw, b);
    let mut cr = crossings(p, st, atm, &sw, b, &mut warnings);
    let mut unstable_at_start: Vec<usize> = sw
        .roots
        .iter()
        .enumerate()
        .filter(|(_, r)| r[0].s.re > 0.0)
        .map(|(i, _)| i + 1)
        .collect();
    let aero_free = classify(free, &mut br, &mut cr, &mut unstable_at_start);
    super::crossings::drop_roundoff(st, &br, &mut cr, &mut warnings);
    common_warnings(method, &br, &cr, &unstable_at_start, v, &mut warnings);
    // The state-space roots use the RFA, which was fitted (and checked) only over the k list: a crossing
    // beyond it is the fit's extrapolation, not the aerodynamics, so it is listed but not the flutter point.
    let mut flutter_crossings = cr.clone();
    if method == Method::StateSpace {
        flutter_crossings.retain(|c| c.k_in_list);
        // a branch unstable only where its k is beyond the list is the fit's extrapolation too
        for b in br.iter().filter(|b| !b.aero_free) {
            let beyond: Vec<&super::result::VgPoint> = b
                .points
                .iter()
                .filter(|p| p.real_part_1_s > 0.0 && !p.k_in_list)
                .collect();
            if let (Some(first), Some(last)) = (beyond.first(), beyond.last()) {
                let k_top = beyond.iter().map(|p| p.reduced_frequency).fold(0.0, f64::max);
                warnings.push(format!(
                    "state_space: the branch of mode {} is unstable at {:.0}-{:.0} m/s where its k (up to {k_top:.3}) lies beyond \
                     the k list the RFA was fitted over: that is the RFA's extrapolation, not flutter; to solve it, \
                     extend aero.reduced_frequencies up to k = {:.2}",
                    b.mode,
                    first.velocity_m_s,
                    last.velocity_m_s,
                    1.25 * k_top
                ));
            }
        }
        for c in cr.iter().filter(|c| !c.k_in_list && c.becomes_unstable) {
            warnings.push(format!(
                "state_space: the crossing of mode {} at {:.2} m/s ({:.2} Hz) has k = {:.3}, beyond the k list the RFA \
                 was fitted over: not reported as flutter (the RFA is extrapolated there); to solve it, extend \
                 aero.reduced_frequencies up to k = {:.2}",
                c.mode,
                c.velocity_m_s,
                c.frequency_hz,
                c.reduced_frequency,
                1.25 * c.reduced_frequency
            ));
        }
    }
    let unconverged: usize = br
        .iter()
        .map(|b| b.points.iter().filter(|p| !p.converged).count())
        .sum();
    if unconverged > 0 {
        warnings.push(format!(
            "{unconverged} points did not converge (marked converged = false); use more velocities"
        ));
    }
    Ok(MethodResult {
        method,
        mach,
        atmosphere: *atm,
        velocity_range_m_s: [v[0], v[v.len() - 1]],
        flutter: first_flutter(&flutter_crossings),
        branches: br,
        crossings: cr,
        divergence: None,
        unstable_at_start,
        aero_free,
        warnings,
        solve_time_s: 0.0,
    })
}

fn common_warnings(
    method: Method,
    br: &[super::result::Branch],
    cr: &[super::result::Crossing],
    unstable_at_start: &[usize],
    v: &[f64],
    warnings: &mut Vec<String>,
) {
    for m in unstable_at_start {
        warnings.push(format!(
            "{}: the branch of mode {m} is already unstable at {} m/s (the start of the range); its onset is below it",
            method.name(),
            v[0]
        ));
    }
    // one line for every branch that leaves the k list inside the range (high modes at low speed)
    let mut outside: Vec<(usize, f64, f64, f64)> = Vec::new();
    for b in br {
        let out: Vec<&super::result::VgPoint> = b
            .points
            .iter()
            .filter(|p| !p.k_in_list && p.velocity_m_s >= v[0] && p.velocity_m_s <= v[v.len() - 1])
            .collect();
        if let (Some(first), Some(last)) = (out.first(), out.last()) {
            let kmax = out.iter().map(|p| p.reduced_frequency).fold(0.0, f64::max);
            outside.push((b.mode, kmax, first.velocity_m_s, last.velocity_m_s));
        }
    }
    if !outside.is_empty() {
        let list: Vec<String> = outside
            .iter()
            .map(|(m, k, a, b)| format!("mode {m} (k up to {k:.3}, {a:.0}-{b:.0} m/s)"))
            .collect();
        let what = match method {
            Method::StateSpace => "outside the fitted k range, the RFA was used beyond its fit",
            _ => "outside the k list, Q was extrapolated linearly",
        };
        warnings.push(format!(
            "{}: {what} for the branches of {}; extend aero.reduced_frequencies if those branches matter",
            method.name(),
            list.join(", ")
        ));
    }
    if let Some(f) = first_flutter(cr) {
        if !f.k_in_list {
            warnings.push(format!(
                "{}: the flutter reduced frequency {:.4} is outside the k list: the k list does not bracket the flutter k; \
                 extend aero.reduced_frequencies past it",
                method.name(),
                f.reduced_frequency
            ));
        }
    }
}

fn k_sweep(
    st: &Structure,
    spline: &GafSpline,
    b: f64,
    atm: &Atmosphere,
    set: &FlutterSettings,
    mach: f64,
    free: &[AeroFreeMode],
) -> Result<MethodResult, FlutterError> {
    let v = &set.velocities_m_s;
    let (v_lo, v_hi) = (v[0], v[v.len() - 1]);
    let Atmosphere::Fixed { density_kg_m3 } = *atm else {
        return Err(invalid(
            "flutter.methods",
            "k",
            "the k method runs at a fixed density (V comes out of its eigenvalues); use pk or state_space for a matched-point sweep",
        ));
    };
    let (k_first, k_hi) = spline.k_range();
    let k_lo = if k_first > 0.0 {
        k_first
    } else {
        // 2 % of the largest k (docs/flutter.md): the grid stops short of k = 0, where V = ωb/k is infinite
        0.02 * k_hi
    };
    let n = set.k_points;
    let grid: Vec<f64> = (0..n)
        .map(|i| k_hi * (k_lo / k_hi).powf(i as f64 / (n - 1) as f64))
        .collect();
    let km = KMethod::new(st, spline, b, density_kg_m3)?;
    let roots = km.sweep(&grid)?;
    let (mut branches, mut crossings, mut warnings) = km.analyse(&roots)?;
    crossings.retain(|c| c.velocity_m_s >= v_lo && c.velocity_m_s <= v_hi);
    // the k grid's reach in V
    let v_at = |i: usize| {
        roots
            .iter()
            .filter(|r| !r[i].ended)
            .map(|r| r[i].omega * b / r[i].k)
            .fold(f64::INFINITY, f64::min)
    };
    let v_top = v_at(n - 1);
    if v_top < v_hi && first_flutter(&crossings).is_none() {
        warnings.push(format!(
            "k: at the smallest k {k_lo:.4} the branches reach only {v_top:.1} m/s < {v_hi} m/s, so the k list does not \
             bracket a flutter k below it; add smaller reduced frequencies to aero.reduced_frequencies"
        ));
    }
    let mut unstable_at_start: Vec<usize> = branches
        .iter()
        .filter(|b| b.points.first().and_then(|p| p.damping_g).is_some_and(|g| g > 0.0))
        .map(|b| b.mode)
        .collect();
    let aero_free = classify(free, &mut branches, &mut crossings, &mut unstable_at_start);
    common_warnings(Method::K, &branches, &crossings, &[], v, &mut warnings);
    for b in &mut branches {
        b.points.sort_by(|p, q| p.velocity_m_s.total_cmp(&q.velocity_m_s));
    }
    let a0 = spline.eval(0.0).0.map(|z| z.re);
    Ok(MethodResult {
        method: Method::K,
        mach,
        atmosphere: *atm,
        velocity_range_m_s: [v_lo, v_hi],
        flutter: first_flutter(&crossings),
        branches,
        crossings,
        divergence: divergence(st, &a0, atm)?,
        unstable_at_start,
        aero_free,
        warnings,
        solve_time_s: 0.0,
    })
}
