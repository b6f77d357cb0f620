//! The linear DWT loop in continuous time, one state space over velocity (issue "the linear loop"):
//!
//!   ideal:       structure(f) → [U; U̇; Ü] → [compensation] → aero(V) → f_ref → [band limit] → delay → f
//!   controlled:  rig(V_amp) → [U; U̇; Ü] → ... → delay → e = f_ref − f_meas → H∞ K → V_amp
//!
//! Every block is an `lti::StateSpace`; the loop is their `append`, closed by one wiring matrix. Its
//! eigenvalues at each V give the loop's stability; the lowest V where the spectral abscissa crosses zero is
//! the loop's flutter (or divergence) speed. The delay and the computer's latency are Padé approximants
//! here (exact shift registers in the time-domain loop).

use super::aero::LoopAero;
use super::blocks;
use crate::equivalence::Equivalence;
use crate::lti::{pade, StateSpace, Wiring};
use serde::{Deserialize, Serialize};

/// How the force references reach the structure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Actuation {
    /// f = f_ref: the structure alone, driven by point forces.
    Ideal { structure: StateSpace },
    /// Exciters under the H∞ controller: `rig` maps amplifier voltages to [U; U̇; Ü; f; I] (5j),
    /// `controller` maps the force error to the voltages.
    Controlled { rig: StateSpace, controller: StateSpace },
}

/// Options of the loop's signal path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SignalPath {
    /// Pure delay between measurement and applied force (s).
    pub delay_s: f64,
    /// Padé order of the delay in continuous time.
    pub pade_order: usize,
    /// Second-order Butterworth low-pass on the force references (Hz), if any.
    pub band_limit_hz: Option<f64>,
    /// Extrapolate the measured motion this far ahead (s) to compensate the delay (0: off).
    pub compensation_s: f64,
    /// Computational latency (s): the loop's computer publishes at the end of each frame what it computed
    /// from the samples at its start, so the force references reach the force path, and the controller's
    /// voltages the amplifiers, this much late (0: zero latency; the FMU family: one loop step). Here a
    /// pure delay on the aero path (added to `delay_s`, Padé) and, on the controller's output, the Tustin
    /// image of one sample (`blocks::tustin_delay`: the continuous controller is the Tustin image of the
    /// discrete one); the time-domain loop shifts whole samples.
    #[serde(default)]
    pub latency_s: f64,
}

impl SignalPath {
    pub fn delay(delay_s: f64) -> SignalPath {
        SignalPath {
            delay_s,
            pade_order: 6,
            band_limit_hz: None,
            compensation_s: 0.0,
            latency_s: 0.0,
        }
    }

    /// The same path with a computational latency of `latency_s`.
    pub fn with_latency(self, latency_s: f64) -> SignalPath {
        SignalPath { latency_s, ..self }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearLoop {
    pub actuation: Actuation,
    pub aero: LoopAero,
    pub eq: Equivalence,
    pub path: SignalPath,
    pub density_kg_m3: f64,
}

/// One point of the loop's stability: the spectral abscissa and the root that sets it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Abscissa {
    pub velocity_m_s: f64,
    /// Largest real part of the closed loop's eigenvalues (1/s).
    pub growth_rate_1_s: f64,
    /// Its imaginary part as a frequency (Hz; 0 for a real root: divergence).
    pub frequency_hz: f64,
    pub n_states: usize,
}

// Growth below ROUNDOFF_FRACTION of the structure's least decay rate (ζω), or below a damping g of ROUNDOFF_G
// whatever the structure's damping, is round-off, not flutter: the thresholds of the flutter crossings.
pub use crate::flutter::crossings::{ROUNDOFF_FRACTION, ROUNDOFF_G};

/// What a velocity scan of the loop found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scan {
    Onset(LoopOnset),
    Stable,
    /// Unstable already at the first speed: the root that sets the abscissa there.
    UnstableAtStart(Abscissa),
}

/// The loop's first instability over a velocity range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LoopOnset {
    pub velocity_m_s: f64,
    pub frequency_hz: f64,
    /// "flutter" (an oscillatory root) or "divergence" (a real one).
    pub kind: &'static str,
}

impl LinearLoop {
    /// The autonomous closed loop at flow velocity `v` (its A matrix is what matters; B, C keep the
    /// external inputs and every block output for frequency responses).
    pub fn closed(&self, v: f64) -> Result<StateSpace, String> {
        let j = self.eq.n_points;
        let aero = self.aero.block(&self.eq, v, self.density_kg_m3);
        let comp = StateSpace::gain(blocks::extrapolation(self.path.compensation_s, j));
        let mut forcing = comp.then(&aero);
        if let Some(fc) = self.path.band_limit_hz {
            forcing = forcing.then(&blocks::band_limit(fc, j)?);
        }
        let lat = self.path.latency_s;
        let forcing = forcing.then(&pade(self.path.delay_s + lat, self.path.pade_order, j)?);
        // forcing: [U; U̇; Ü] (3j) → delayed force reference (j)
        match &self.actuation {
            Actuation::Ideal { structure } => {
                // inputs [f (j), motion (3j)], outputs [motion (3j), f_ref delayed (j)]
                let sys = structure.append(&forcing);
                let w = Wiring::new(4 * j, 4 * j)
                    .connect(0, 3 * j, j, 1.0)
                    .connect(j, 0, 3 * j, 1.0);
                sys.close(&w.h)
            }
            Actuation::Controlled { rig, controller } => {
                // inputs [V (j), motion (3j), e (j)], outputs [rig y (5j), f_ref delayed (j), V_K (j)]
                let controller = controller.then(&blocks::tustin_delay(lat, j)?);
                let sys = rig.append(&forcing).append(&controller);
                let w = Wiring::new(5 * j, 7 * j)
                    .connect(0, 6 * j, j, 1.0) // amplifier voltages from the controller
                    .connect(j, 0, 3 * j, 1.0) // sensors at the points
                    .connect(4 * j, 5 * j, j, 1.0) // e = f_ref(delayed) ...
                    .connect(4 * j, 3 * j, j, -1.0); // ... − f measured
                sys.close(&w.h)
            }
        }
    }

    pub fn abscissa(&self, v: f64) -> Result<Abscissa, String> {
        let cl = self.closed(v)?;
        let ev = cl.poles("closed DWT loop").map_err(|e| e.to_string())?;
        let top = ev
            .iter()
            .max_by(|a, b| a.re.total_cmp(&b.re))
            .ok_or_else(|| "the closed loop has no states".to_string())?;
        Ok(Abscissa {
            velocity_m_s: v,
            growth_rate_1_s: top.re,
            frequency_hz: top.im.abs() / (2.0 * std::f64::consts::PI),
            n_states: cl.n_states(),
        })
    }

    /// The growth rate (1/s) a root of angular frequency `omega` must exceed to count as unstable: a small
    /// fraction of the least-damped pole's decay of the actuation block (ζω of the structure, or of the rig
    /// with its exciters), floored at a g of ROUNDOFF_G (an undamped structure: what the eigenvalue solver's
    /// round-off leaves on a neutral mode is not flutter).
    pub fn growth_tolerance_1_s(&self, omega: f64) -> Result<f64, String> {
        let a = match &self.actuation {
            Actuation::Ideal { structure } => structure,
            Actuation::Controlled { rig, .. } => rig,
        };
        let least = a
            .poles("the loop's structure")
            .map_err(|e| e.to_string())?
            .iter()
            .filter(|p| p.im > 0.0)
            .map(|p| -p.re)
            .fold(f64::INFINITY, f64::min);
        let least = if least.is_finite() { least.max(0.0) } else { 0.0 };
        Ok((ROUNDOFF_FRACTION * least).max(0.5 * ROUNDOFF_G * omega.abs()))
    }

    /// Whether a root counts as growing (above the round-off tolerance at its frequency).
    pub fn grows(&self, a: &Abscissa) -> Result<bool, String> {
        let tol = self.growth_tolerance_1_s(2.0 * std::f64::consts::PI * a.frequency_hz)?;
        Ok(a.growth_rate_1_s > tol)
    }

    /// The lowest velocity in `[v_lo, v_hi]` where the loop turns unstable: a scan of `n` speeds, then
    /// bisection to 1e-6 relative. None when it is stable over the whole range; an error when it is
    /// unstable already at `v_lo` (a spurious or real low-speed instability the caller must see).
    pub fn onset(&self, v_lo: f64, v_hi: f64, n: usize) -> Result<Option<LoopOnset>, String> {
        match self.scan(v_lo, v_hi, n)? {
            Scan::Onset(o) => Ok(Some(o)),
            Scan::Stable => Ok(None),
            Scan::UnstableAtStart(first) => Err(format!(
                "the loop is unstable already at {v_lo:.1} m/s, the start of the velocity range (root at {:.2} Hz growing at {:.3e} 1/s): check the aero model's fit at that speed and the controller",
                first.frequency_hz, first.growth_rate_1_s
            )),
        }
    }

    /// `onset`, with the root it saw when the loop is unstable already at `v_lo`. Growth at or below
    /// `growth_tolerance_1_s` is round-off, not an instability.
    pub fn scan(&self, v_lo: f64, v_hi: f64, n: usize) -> Result<Scan, String> {
        scan_with(v_lo, v_hi, n, 1e-6, |v| {
            let a = self.abscissa(v)?;
            Ok((self.grows(&a)?, a))
        })
    }

    /// The same loop with the air switched off (ρ = 0: no aerodynamic force, the lag states decouple): its
    /// least stable root at `v` says whether the loop itself (structure, exciters, controller, path) is stable.
    pub fn without_aero(&self, v: f64) -> Result<Abscissa, String> {
        LinearLoop {
            density_kg_m3: 0.0,
            ..self.clone()
        }
        .abscissa(v)
    }
}

/// The lowest velocity in [v_lo, v_hi] where `grows` turns true: `n` speeds, then bisection to `rel_tol`.
/// `grows(v)` says whether the loop grows at v and gives the root that sets its abscissa; shared by the
/// continuous loop and the sampled one (`sampled::scan`).
pub fn scan_with(
    v_lo: f64,
    v_hi: f64,
    n: usize,
    rel_tol: f64,
    mut grows: impl FnMut(f64) -> Result<(bool, Abscissa), String>,
) -> Result<Scan, String> {
    let (g0, first) = grows(v_lo)?;
    if g0 {
        return Ok(Scan::UnstableAtStart(first));
    }
    let n = n.max(1);
    let mut prev = v_lo;
    for i in 1..=n {
        let v = v_lo + (v_hi - v_lo) * i as f64 / n as f64;
        let (g, a) = grows(v)?;
        if g {
            let (mut lo, mut hi, mut top) = (prev, v, a);
            while hi - lo > rel_tol * hi {
                let mid = 0.5 * (lo + hi);
                let (gm, am) = grows(mid)?;
                if gm {
                    hi = mid;
                    top = am;
                } else {
                    lo = mid;
                }
            }
            // the root that crossed is the one just above the boundary
            let kind = if top.frequency_hz < 1e-6 {
                "divergence"
            } else {
                "flutter"
            };
            return Ok(Scan::Onset(LoopOnset {
                velocity_m_s: 0.5 * (lo + hi),
                frequency_hz: top.frequency_hz,
                kind,
            }));
        }
        prev = v;
    }
    Ok(Scan::Stable)
}
