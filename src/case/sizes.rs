//! Size checks at case-check time: the demo sweep's record and step count, the flutter sweeps
//! and the FE model, estimated by `crate::limits` from the case values alone, so a run that
//! cannot fit is refused before anything is allocated.

use super::{CaseError, LoadedCase};
use crate::flutter::Method;
use crate::limits::{self, Estimate, MemoryLimit, MAX_INTERNAL_STEPS, MAX_SWEEP_POINTS};

/// Every size check of the case against the memory limit of this machine.
pub fn check(lc: &LoadedCase) -> Result<(), CaseError> {
    let limit = MemoryLimit::from_env();
    demo(lc, &limit)?;
    flutter(lc, &limit)?;
    fe(lc, &limit)
}

fn over(
    lc: &LoadedCase,
    key: &str,
    value: f64,
    e: &Estimate,
    limit: &MemoryLimit,
    hint: &str,
) -> Result<(), CaseError> {
    e.check(limit)
        .map_err(|reason| lc.invalid(key, super::num(value), format!("{reason}; {hint}")))
}

/// The record holds (duration + tail) / communication step samples of the voltage and every
/// force; the rig takes (duration + tail) / internal step steps.
fn demo(lc: &LoadedCase, limit: &MemoryLimit) -> Result<(), CaseError> {
    let c = &lc.case;
    let d = &c.demo;
    let span_s = d.sweep_duration_s + d.tail_s;
    let samples = (span_s / d.communication_step_s).round();
    let defaults = super::DemoSection::default();
    let default_span = defaults.sweep_duration_s + defaults.tail_s;
    // Blame what grew most against the defaults: the step, or the longer of the two spans.
    let (span_key, span_value) = if d.sweep_duration_s >= d.tail_s {
        ("demo.sweep_duration_s", d.sweep_duration_s)
    } else {
        ("demo.tail_s", d.tail_s)
    };
    let e = limits::sweep_record(samples, c.exciters.len().max(1));
    if defaults.communication_step_s / d.communication_step_s >= span_s / default_span {
        let hint = "lengthen it or shorten the sweep";
        over(lc, "demo.communication_step_s", d.communication_step_s, &e, limit, hint)?;
    } else {
        let hint = "shorten it or lengthen demo.communication_step_s";
        over(lc, span_key, span_value, &e, limit, hint)?;
    }
    let steps = span_s / c.rig.internal_step_s;
    if steps > MAX_INTERNAL_STEPS {
        let reason = format!(
            "the demo sweep would take {steps:.1e} internal rig steps ({span_s} s at this step), over the cap of {MAX_INTERNAL_STEPS:.0e} (tens of minutes of run time)"
        );
        let default_step = super::RigSection::default().internal_step_s;
        return Err(if default_step / c.rig.internal_step_s >= span_s / default_span {
            lc.invalid(
                "rig.internal_step_s",
                super::num(c.rig.internal_step_s),
                format!("{reason}; lengthen it (10 kHz resolves the rig)"),
            )
        } else {
            lc.invalid(span_key, super::num(span_value), format!("{reason}; shorten it"))
        });
    }
    Ok(())
}

/// p-k and state-space sweeps have `n_velocities` points, the k method `k_points`, at every
/// Mach number, for every branch (one per mode kept).
fn flutter(lc: &LoadedCase, limit: &MemoryLimit) -> Result<(), CaseError> {
    let c = &lc.case;
    let Some(f) = &c.flutter else { return Ok(()) };
    for (key, n, what) in [
        ("flutter.n_velocities", f.n_velocities, "velocities"),
        ("flutter.k_points", f.k_points, "reduced frequencies"),
    ] {
        if n > MAX_SWEEP_POINTS {
            return Err(lc.invalid(
                key,
                n,
                format!(
                    "more than {MAX_SWEEP_POINTS} {what}: far finer than a V-g plot shows, and minutes to hours of run time \
                     (crossings are refined between the grid points anyway); use a few hundred"
                ),
            ));
        }
    }
    let n_mach = f
        .mach
        .as_ref()
        .map(Vec::len)
        .or(c.aero.as_ref().map(|a| a.mach.len()))
        .unwrap_or(1)
        .max(1) as f64;
    let count = |m: Method| f.methods.iter().filter(|x| **x == m).count() as f64;
    let v_points = f.n_velocities as f64 * n_mach * (count(Method::Pk) + count(Method::StateSpace));
    let k_points = f.k_points as f64 * n_mach * count(Method::K);
    // The branch count is only known after the modes; the case's own numbers are a lower bound.
    let (branch_key, n_branches) = match c.aero.as_ref().and_then(|a| a.n_modes) {
        Some(n) => ("aero.n_modes", n),
        None => ("structure.n_modes", c.structure.n_modes.unwrap_or(1)),
    };
    let e = limits::flutter_points(v_points + k_points, n_branches);
    // a branch count raised on the command line is what to blame, not a line of the file
    if lc.is_overridden(branch_key) {
        over(lc, branch_key, n_branches as f64, &e, limit, "use fewer modes")
    } else if v_points >= k_points {
        over(
            lc,
            "flutter.n_velocities",
            f.n_velocities as f64,
            &e,
            limit,
            "use fewer",
        )
    } else {
        over(lc, "flutter.k_points", f.k_points as f64, &e, limit, "use fewer")
    }
}

/// Nodes and elements of the `[fe]` section, counted from its generators and lists.
fn fe(lc: &LoadedCase, limit: &MemoryLimit) -> Result<(), CaseError> {
    let Some(fe) = &lc.case.fe else { return Ok(()) };
    let mut nodes = fe.nodes.len() as f64;
    let mut elements = (fe.shells.len() + fe.beams.len()) as f64;
    // The biggest generator is named in the message: (key, value, elements).
    let mut biggest: Option<(String, f64, f64)> = None;
    let mut grid = |key: String, nx: usize, ny: usize, triangles: bool, xk: &str, yk: &str| {
        let n = (nx as f64 + 1.0) * (ny as f64 + 1.0);
        let e = nx as f64 * ny as f64 * if triangles { 2.0 } else { 1.0 };
        let (k, v) = if nx >= ny { (xk, nx) } else { (yk, ny) };
        if biggest.as_ref().is_none_or(|b| e > b.2) {
            biggest = Some((format!("{key}.{k}"), v as f64, e));
        }
        (n, e)
    };
    for (i, p) in fe.trapezoid_plates.iter().enumerate() {
        let (n, e) = grid(
            format!("fe.trapezoid_plates[{}]", i + 1),
            p.elements_chordwise,
            p.elements_spanwise,
            p.triangles,
            "elements_chordwise",
            "elements_spanwise",
        );
        nodes += n;
        elements += e;
    }
    for (i, p) in fe.rectangular_plates.iter().enumerate() {
        let (n, e) = grid(
            format!("fe.rectangular_plates[{}]", i + 1),
            p.elements_x,
            p.elements_y,
            p.triangles,
            "elements_x",
            "elements_y",
        );
        nodes += n;
        elements += e;
    }
    for (i, l) in fe.beam_lines.iter().enumerate() {
        let e = l.n_elements as f64;
        nodes += (e - 1.0).max(0.0);
        elements += e;
        if biggest.as_ref().is_none_or(|b| e > b.2) {
            biggest = Some((format!("fe.beam_lines[{}].n_elements", i + 1), e, e));
        }
    }
    let n_modes = lc.case.structure.n_modes.unwrap_or(12);
    let e = limits::fe_model(nodes, elements, n_modes);
    // The mode count is to blame when its basis is most of the estimate.
    if limits::lanczos_basis_bytes(nodes, n_modes) > 0.5 * e.bytes {
        return over(
            lc,
            "structure.n_modes",
            n_modes as f64,
            &e,
            limit,
            "ask for fewer modes",
        );
    }
    let (key, value) = biggest.map(|(k, v, _)| (k, v)).unwrap_or(("fe".into(), elements));
    over(lc, &key, value, &e, limit, "use a coarser mesh")
}
