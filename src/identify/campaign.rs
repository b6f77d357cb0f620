//! A flutter-test campaign on the time-domain DWT loop: test points at rising speed, each excited (a pluck,
//! or band-limited random forces added to the force references), its modes identified from the measured
//! point displacements and tracked from the point before, the onset predicted after each point, and the
//! next speed chosen so that it stays below `up_to` × the prediction; the campaign stops when the margin
//! left, 1 − V/V_predicted, falls below 1 − `up_to`.

use super::arma;
use super::margin::{discrete, zimmerman_weissenburger};
use super::modes::{nearest, track_all, Mode};
use super::predict::{predict, Abscissa, Extrapolation, Prediction, Sample};
use super::record::{identify, Excitation, IdentifySettings, PointRecord};
use super::{invalid, IdentifyError};
use crate::closed_loop::time_domain::{TimeLoop, TimeSettings};
use crate::closed_loop::LinearLoop;
use nalgebra::Complex;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// Which stability measure the campaign extrapolates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Damping ratio of the critical mode, against speed.
    Damping,
    /// Zimmerman-Weissenburger margin of the coupling pair, quadratic in dynamic pressure.
    Margin,
    /// Discrete-time (Jury) margin of the pair's AR roots, quadratic in dynamic pressure.
    Arma,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CampaignSettings {
    pub excitation: Excitation,
    /// Length of each test point's record (s): the whole record for random forcing (cut into
    /// `replicates` segments), each of `replicates` plucks otherwise.
    pub record_s: f64,
    /// Sensor noise ε (fraction of each sensor's RMS, the loop's own noise model).
    pub sensor_noise: f64,
    pub seed: u64,
    /// Test points stop below this fraction of the predicted onset.
    pub up_to: f64,
    pub method: Method,
    pub max_points: usize,
    /// Replicates per point (plucks with fresh noise, or record segments): the bootstrap's material.
    pub replicates: usize,
    /// The first point, as a fraction of the pre-test (analysis) flutter speed.
    pub start_fraction: f64,
    /// Random forcing: cut-off of its low pass (Hz).
    pub forcing_band_hz: f64,
    pub identify: IdentifySettings,
    pub bootstrap: usize,
    /// The pre-test (analysis) flutter frequency (Hz), when known: the coupling pair is sought among the
    /// pairs whose frequencies bracket it (within PAIR_BRACKET) at the first point both are seen.
    #[serde(default)]
    pub pre_test_frequency_hz: Option<f64>,
}

/// How far outside its pair's frequencies the pre-test flutter frequency may lie (relative).
const PAIR_BRACKET: f64 = 0.1;

impl Default for CampaignSettings {
    fn default() -> Self {
        CampaignSettings {
            excitation: Excitation::Pluck,
            record_s: 2.0,
            sensor_noise: 0.05,
            seed: 1,
            up_to: 0.9,
            method: Method::Damping,
            max_points: 8,
            replicates: 4,
            start_fraction: 0.5,
            forcing_band_hz: 60.0,
            identify: IdentifySettings::default(),
            bootstrap: 400,
            pre_test_frequency_hz: None,
        }
    }
}

impl CampaignSettings {
    pub fn validate(&self) -> Result<(), IdentifyError> {
        if !(self.up_to.is_finite() && self.up_to > 0.0 && self.up_to < 1.0) {
            return Err(invalid("--up-to", self.up_to, "must be inside (0, 1)"));
        }
        if !(self.record_s.is_finite() && self.record_s > 0.0) {
            return Err(invalid("--record-s", self.record_s, "must be finite and > 0"));
        }
        if !(self.sensor_noise.is_finite() && (0.0..1.0).contains(&self.sensor_noise)) {
            return Err(invalid(
                "--noise-percent",
                100.0 * self.sensor_noise,
                "must be in [0, 100)",
            ));
        }
        if self.max_points < 3 {
            return Err(invalid(
                "--points",
                self.max_points,
                "a campaign needs at least 3 test points",
            ));
        }
        if self.replicates < 2 {
            return Err(invalid(
                "--replicates",
                self.replicates,
                "at least 2 (the bootstrap needs scatter)",
            ));
        }
        if !(self.start_fraction > 0.0 && self.start_fraction < self.up_to) {
            return Err(invalid(
                "start_fraction",
                self.start_fraction,
                "must be inside (0, up_to)",
            ));
        }
        Ok(())
    }
}

/// One test point: the tracked modes (mean over the replicates), each replicate's, the loop's
/// eigenvalues nearest to them, and the margins of the coupling pair.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TestPoint {
    pub velocity_m_s: f64,
    /// Mean of the replicates, one per tracked mode (None where it was lost).
    pub modes: Vec<Option<Mode>>,
    #[serde(skip)]
    pub replicates: Vec<Vec<Option<Mode>>>,
    /// The loop's eigenvalue nearest to each tracked mode (the check).
    pub eigen: Vec<Option<Mode>>,
    /// ZW margin and discrete margin of each replicate (of the pair chosen at the end).
    pub zw_margin: Vec<f64>,
    pub discrete_margin: Vec<f64>,
    #[serde(skip)]
    ar_poles: Vec<Vec<Complex<f64>>>,
    /// The first replicate's record, as measured (for `dwt test --write-records`).
    #[serde(skip)]
    pub first_record: Option<PointRecord>,
}

/// What a campaign found.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Campaign {
    pub points: Vec<TestPoint>,
    /// The predictions of every method from the same points (the one asked for first in `method`).
    pub damping_speed: Option<Prediction>,
    pub damping_pressure: Option<Prediction>,
    pub margin: Option<Prediction>,
    pub arma: Option<Prediction>,
    pub method: Method,
    /// Index of the mode the damping methods extrapolate (the first whose damping fit reaches zero).
    pub damping_mode: usize,
    /// Index of the critical mode and of its partner in the coupling pair.
    pub critical_mode: usize,
    pub partner_mode: Option<usize>,
    pub stopped_because: String,
    pub settings: CampaignSettings,
    /// Air density of the dynamic pressure the margins are fitted in (kg/m³).
    pub density_kg_m3: f64,
}

impl Campaign {
    pub fn prediction(&self) -> Option<&Prediction> {
        match self.method {
            Method::Damping => self.damping_speed.as_ref(),
            Method::Margin => self.margin.as_ref(),
            Method::Arma => self.arma.as_ref(),
        }
    }
}

/// The time loop and what a campaign needs of the linear loop.
pub struct Rig<'a> {
    pub time: TimeLoop,
    pub linear: &'a LinearLoop,
}

fn records(rig: &mut Rig, v: f64, s: &CampaignSettings, point: usize) -> Vec<PointRecord> {
    let dt = rig.time.step_s();
    let j = rig.time.n_points();
    // random forcing is held over the identification's sample (a whole number of loop steps), and the
    // points are read at the start of each hold: the forces to the points are then an exact discrete
    // system at that rate, whose Markov parameters the ARX fit recovers
    let hold = match s.excitation {
        Excitation::Pluck => 1,
        Excitation::Random => ((1.0 / s.identify.sample_rate_hz) / dt).round().max(1.0) as usize,
    };
    let n_total = (s.record_s / dt).round() as usize / hold;
    let seed = s.seed.wrapping_mul(1_000_003).wrapping_add(point as u64 * 101);
    let random = s.excitation == Excitation::Random;
    // (point motions, the forcing, each sensor's noise-free RMS)
    let run = |tl: &mut TimeLoop, noise: Option<&[f64]>, rseed: u64| -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let ts = TimeSettings {
            step_s: dt,
            sensor_noise: 0.0,
            seed: rseed,
            disturbance_m: if random { 0.0 } else { 1e-3 },
        };
        tl.start(&ts);
        let mut force = ForceNoise::new(s.forcing_band_hz, dt * hold as f64, j, rseed ^ 0x5eed);
        let mut out = Vec::with_capacity(n_total * j);
        let mut input = Vec::with_capacity(if random { n_total * j } else { 0 });
        let mut sq = vec![0.0; 3 * j];
        let mut f = vec![0.0; j];
        for _ in 0..n_total {
            if random {
                force.next(&mut f);
                tl.set_excitation(&f);
                input.extend_from_slice(&f);
            }
            for step in 0..hold {
                tl.step(v, noise);
                let l = tl.last();
                if step == 0 {
                    out.extend_from_slice(l.displacement_m);
                }
                for (q, y) in sq.iter_mut().zip(l.sensors_clean) {
                    *q += y * y;
                }
            }
        }
        tl.set_excitation(&vec![0.0; j]);
        let n_steps = (n_total * hold).max(1) as f64;
        (out, input, sq.iter().map(|q| (q / n_steps).sqrt()).collect())
    };
    let record = |tl: &mut TimeLoop, rseed: u64| -> PointRecord {
        let (data, input) = if s.sensor_noise > 0.0 {
            // the loop's noise model: ε × each sensor's noise-free RMS over the run (a clean run first)
            let (_, _, rms) = run(tl, None, rseed);
            let sd: Vec<f64> = rms.iter().map(|r| s.sensor_noise * r).collect();
            let (d, u, _) = run(tl, Some(&sd), rseed);
            (d, u)
        } else {
            let (d, u, _) = run(tl, None, rseed);
            (d, u)
        };
        PointRecord {
            step_s: dt * hold as f64,
            n_points: j,
            data,
            input: random.then_some(input),
        }
    };
    match s.excitation {
        Excitation::Pluck => (0..s.replicates)
            .map(|r| record(&mut rig.time, seed + r as u64))
            .collect(),
        Excitation::Random => {
            let whole = record(&mut rig.time, seed);
            let seg = whole.n_samples() / s.replicates;
            (0..s.replicates).map(|r| whole.slice(r * seg, (r + 1) * seg)).collect()
        }
    }
}

/// White noise through two one-pole low passes at `fc`: band-limited forcing, unit RMS before filtering.
struct ForceNoise {
    a: f64,
    s1: Vec<f64>,
    s2: Vec<f64>,
    rng: ChaCha8Rng,
}

impl ForceNoise {
    fn new(fc_hz: f64, dt: f64, j: usize, seed: u64) -> ForceNoise {
        ForceNoise {
            a: (-2.0 * std::f64::consts::PI * fc_hz * dt).exp(),
            s1: vec![0.0; j],
            s2: vec![0.0; j],
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }
    fn next(&mut self, out: &mut [f64]) {
        for ((o, s1), s2) in out.iter_mut().zip(&mut self.s1).zip(&mut self.s2) {
            let w: f64 = StandardNormal.sample(&mut self.rng);
            *s1 = self.a * *s1 + (1.0 - self.a) * w;
            *s2 = self.a * *s2 + (1.0 - self.a) * *s1;
            *o = *s2;
        }
    }
}

/// The identified modes of a record, continued from `previous` (or all of them at the first point).
fn identified(
    rec: &PointRecord,
    s: &CampaignSettings,
    previous: Option<&[Option<Mode>]>,
) -> Result<Vec<Option<Mode>>, IdentifyError> {
    let modes = identify(rec, s.excitation, &s.identify)?;
    Ok(match previous {
        None => modes.into_iter().map(Some).collect(),
        Some(prev) => track_all(prev, &modes, 0.15),
    })
}

fn mean_mode(ms: &[&Mode]) -> Option<Mode> {
    let n = ms.len() as f64;
    let first = ms.first()?;
    Some(Mode {
        frequency_hz: ms.iter().map(|m| m.frequency_hz).sum::<f64>() / n,
        damping_ratio: ms.iter().map(|m| m.damping_ratio).sum::<f64>() / n,
        growth_rate_1_s: ms.iter().map(|m| m.growth_rate_1_s).sum::<f64>() / n,
        shape: first.shape.clone(),
        participation: ms.iter().map(|m| m.participation).sum::<f64>() / n,
    })
}

/// One test point at `v`.
pub fn test_point(
    rig: &mut Rig,
    v: f64,
    s: &CampaignSettings,
    index: usize,
    previous: Option<&[Option<Mode>]>,
) -> Result<TestPoint, IdentifyError> {
    let recs = records(rig, v, s, index);
    // the check: the roots of the loop as it ran (sampled, discrete controller), not the continuous loop's,
    // which differ by 0.6 % on the paper plate's heavily damped partner mode
    let poles = crate::closed_loop::sampled::poles(&mut rig.time, v).map_err(IdentifyError::Numerical)?;
    let mut p = from_records(v, &recs, s, previous, &poles)?;
    p.first_record = recs.into_iter().next();
    Ok(p)
}

/// A test point from its replicate records (`dwt identify` on recorded data, `test_point` on the loop's):
/// the modes identified in each, tracked from `previous`, with the nearest of `poles` (the loop's
/// eigenvalues; empty when there are none to check against).
pub fn from_records(
    v: f64,
    recs: &[PointRecord],
    s: &CampaignSettings,
    previous: Option<&[Option<Mode>]>,
    poles: &[Complex<f64>],
) -> Result<TestPoint, IdentifyError> {
    let first = identified(&recs[0], s, previous)?;
    if first.iter().all(|m| m.is_none()) {
        return Err(IdentifyError::Numerical(format!(
            "no mode identified at {v:.2} m/s (lengthen --record-s or lower --noise-percent)"
        )));
    }
    let mut reps = vec![first.clone()];
    let reference = previous.map(|p| p.to_vec()).unwrap_or(first);
    for r in &recs[1..] {
        reps.push(identified(r, s, Some(&reference))?);
    }
    let n_modes = reference.len();
    let modes: Vec<Option<Mode>> = (0..n_modes)
        .map(|k| mean_mode(&reps.iter().filter_map(|r| r[k].as_ref()).collect::<Vec<_>>()))
        .collect();
    // a mode lost here keeps its check: the root nearest the pole it had at the previous point (what the
    // loop says of it, e.g. damped beyond what the selection keeps)
    let eigen = modes
        .iter()
        .enumerate()
        .map(|(k, m)| {
            m.as_ref()
                .or_else(|| previous.and_then(|p| p.get(k)).and_then(|p| p.as_ref()))
                .and_then(|m| nearest(poles, m.pole()))
                .map(|p| Mode::from_pole(p, vec![], 1.0))
        })
        .collect();
    let ar_poles = recs
        .iter()
        .map(|r| {
            let factor = ((1.0 / s.identify.sample_rate_hz) / r.step_s).round().max(1.0) as usize;
            let d = r.decimate(factor);
            arma::fit(&d, s.identify.order)
                .map(|(_, z)| z.iter().map(|zi| zi.ln() / d.step_s).collect())
                .unwrap_or_default()
        })
        .collect();
    Ok(TestPoint {
        velocity_m_s: v,
        modes,
        replicates: reps,
        eigen,
        zw_margin: vec![],
        discrete_margin: vec![],
        ar_poles,
        first_record: None,
    })
}

fn extrapolation(s: &CampaignSettings, abscissa: Abscissa, degree: usize, last: usize, density: f64) -> Extrapolation {
    Extrapolation {
        abscissa,
        degree,
        last,
        reach: 2.0,
        bootstrap: s.bootstrap,
        seed: s.seed,
        density_kg_m3: density,
    }
}

/// Every method's prediction from the points so far. The damping methods follow the mode whose damping
/// extrapolates to the lowest onset; the margins follow the coupling pair (`coupling_pair`), or that
/// mode and its nearest neighbour in frequency when no pair has a margin to fit.
pub fn predictions(points: &mut [TestPoint], s: &CampaignSettings, density: f64, dt_s: f64) -> Campaign {
    let n_modes = points.first().map_or(0, |p| p.modes.len());
    let damping = |k: usize| -> Vec<Sample> {
        points
            .iter()
            .filter_map(|p| {
                let r: Vec<f64> = p
                    .replicates
                    .iter()
                    .filter_map(|r| r[k].as_ref().map(|m| m.damping_ratio))
                    .collect();
                (!r.is_empty()).then_some(Sample {
                    velocity_m_s: p.velocity_m_s,
                    replicates: r,
                })
            })
            .collect()
    };
    let ds = extrapolation(s, Abscissa::Speed, 2, 5, density);
    let mut best: Option<(usize, Prediction)> = None;
    for k in 0..n_modes {
        let smp = damping(k);
        if smp.len() < points.len().min(3) || smp.len() < 2 {
            continue;
        }
        if let Ok(p) = predict(&smp, &ds) {
            let v = p.velocity_m_s.unwrap_or(f64::INFINITY);
            if best
                .as_ref()
                .is_none_or(|b| v < b.1.velocity_m_s.unwrap_or(f64::INFINITY))
            {
                best = Some((k, p));
            }
        }
    }
    let damping_critical = best.as_ref().map_or(0, |b| b.0);
    let damping_speed = best.map(|b| b.1);
    let damping_pressure = predict(
        &damping(damping_critical),
        &extrapolation(s, Abscissa::DynamicPressure, 2, 5, density),
    )
    .ok();
    let q1 = extrapolation(s, Abscissa::DynamicPressure, 1, 3, density);
    // the coupling pair: of the pairs of modes adjacent in frequency at the last point, the one whose
    // margin reaches zero first. Choosing the critical mode by its damping trend alone picked a noisy
    // 60 Hz mode on the experimental plate in 10 of 50 seeded campaigns (predictions 240-350 m/s).
    let (critical, partner) = match coupling_pair(points, &q1, s.pre_test_frequency_hz) {
        Some((a, b)) => (a, Some(b)),
        None => (damping_critical, nearest_partner(points, damping_critical, n_modes)),
    };
    let mut margin = None;
    let mut arma_p = None;
    if let Some(pk) = partner {
        for p in points.iter_mut() {
            p.zw_margin = p
                .replicates
                .iter()
                .filter_map(|r| match (&r[critical], &r[pk]) {
                    (Some(a), Some(b)) => Some(zimmerman_weissenburger(a.pole(), b.pole())),
                    _ => None,
                })
                .collect();
            // the AR roots nearest to the pair's identified poles of the same replicate
            p.discrete_margin = p
                .replicates
                .iter()
                .zip(&p.ar_poles)
                .filter_map(|(r, ar)| {
                    let (a, b) = (r[critical].as_ref()?, r[pk].as_ref()?);
                    let za = nearest(ar, a.pole())?;
                    let zb = nearest(ar, b.pole())?;
                    (za != zb).then(|| discrete((za * dt_s).exp(), (zb * dt_s).exp()))
                })
                .collect();
        }
        let scaled = |f: &dyn Fn(&TestPoint) -> &Vec<f64>| -> Vec<Sample> {
            let scale = points
                .iter()
                .flat_map(f)
                .map(|x| x.abs())
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE);
            points
                .iter()
                .filter(|p| !f(p).is_empty())
                .map(|p| Sample {
                    velocity_m_s: p.velocity_m_s,
                    replicates: f(p).iter().map(|x| x / scale).collect(),
                })
                .collect()
        };
        // the ZW margin falls near linearly in q over the last points (a hump mode bends a quadratic
        // through all of them away from its zero); the discrete margin rises before it falls: a quadratic
        let q2 = extrapolation(s, Abscissa::DynamicPressure, 2, 5, density);
        margin = predict(&scaled(&|p| &p.zw_margin), &q1).ok();
        arma_p = predict(&scaled(&|p| &p.discrete_margin), &q2).ok();
    }
    Campaign {
        points: points.to_vec(),
        damping_speed,
        damping_pressure,
        margin,
        arma: arma_p,
        method: s.method,
        damping_mode: damping_critical,
        critical_mode: critical,
        partner_mode: partner,
        stopped_because: String::new(),
        settings: *s,
        density_kg_m3: density,
    }
}

/// The mode nearest in frequency to `critical` at the last point where both were seen.
fn nearest_partner(points: &[TestPoint], critical: usize, n_modes: usize) -> Option<usize> {
    let p = points.last()?;
    let c = p.modes.get(critical)?.as_ref()?;
    (0..n_modes)
        .filter(|&k| k != critical)
        .filter_map(|k| {
            p.modes[k]
                .as_ref()
                .map(|m| (k, (m.frequency_hz - c.frequency_hz).abs()))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|x| x.0)
}

/// The coupling pair (critical mode first: the less damped at the last point both are seen): among the
/// pairs adjacent in frequency (no other seen mode between them) at some test point, the one whose ZW
/// margin (of the mean poles, fitted as the margin method fits it) predicts the lowest onset. None when no
/// pair has a margin at enough points to fit or none predicts an onset. Adjacency at any point, not only
/// the last: a hump mode damped beyond the selection's ζ 0.5 is lost at the last point (8 of 50
/// paper-plate campaigns at 5 % noise, and random forcing), and its pair must still be a candidate. With
/// the pre-test flutter frequency known, only the pairs that bracket it: a forced record identifies every
/// mode in band, and a pair of noisy 110-120 Hz modes predicted the paper plate's onset 34 % low.
fn coupling_pair(points: &[TestPoint], e: &Extrapolation, pre_test_hz: Option<f64>) -> Option<(usize, usize)> {
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for p in points {
        let mut seen: Vec<(usize, f64)> = p
            .modes
            .iter()
            .enumerate()
            .filter_map(|(k, m)| m.as_ref().map(|m| (k, m.frequency_hz)))
            .collect();
        seen.sort_by(|a, b| a.1.total_cmp(&b.1));
        for w in seen.windows(2) {
            let pair = (w[0].0.min(w[1].0), w[0].0.max(w[1].0));
            if !pairs.contains(&pair) {
                pairs.push(pair);
            }
        }
    }
    let mut best: Option<(f64, usize, usize)> = None;
    for &(a, b) in &pairs {
        if let Some(f) = pre_test_hz {
            // frequencies where the pair is first seen together
            let first = points.iter().find_map(|p| match (&p.modes[a], &p.modes[b]) {
                (Some(x), Some(y)) => Some((x.frequency_hz, y.frequency_hz)),
                _ => None,
            });
            let brackets = first.is_some_and(|(fa, fb)| {
                fa.min(fb) <= f * (1.0 + PAIR_BRACKET) && fa.max(fb) >= f * (1.0 - PAIR_BRACKET)
            });
            if !brackets {
                continue;
            }
        }
        let samples: Vec<Sample> = points
            .iter()
            .filter_map(|p| match (&p.modes[a], &p.modes[b]) {
                (Some(x), Some(y)) => Some(Sample {
                    velocity_m_s: p.velocity_m_s,
                    replicates: vec![zimmerman_weissenburger(x.pole(), y.pole())],
                }),
                _ => None,
            })
            .collect();
        if samples.len() < e.last.min(points.len()).max(2) {
            continue;
        }
        let scale = samples
            .iter()
            .map(|s| s.replicates[0].abs())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let scaled: Vec<Sample> = samples
            .into_iter()
            .map(|s| Sample {
                velocity_m_s: s.velocity_m_s,
                replicates: vec![s.replicates[0] / scale],
            })
            .collect();
        let Some(v) = predict(&scaled, e).ok().and_then(|p| p.velocity_m_s) else {
            continue;
        };
        if best.is_none_or(|b| v < b.0) {
            best = Some((v, a, b));
        }
    }
    let (_, a, b) = best?;
    let last = points
        .iter()
        .rev()
        .find(|p| p.modes[a].is_some() && p.modes[b].is_some())?;
    let zeta = |k: usize| last.modes[k].as_ref().map_or(f64::INFINITY, |m| m.damping_ratio);
    Some(if zeta(a) <= zeta(b) { (a, b) } else { (b, a) })
}

/// The campaign from `start_fraction` × `pre_test_m_s` (the analysis' flutter speed) upward.
pub fn run(rig: &mut Rig, pre_test_m_s: f64, s: &CampaignSettings) -> Result<Campaign, IdentifyError> {
    s.validate()?;
    if !(pre_test_m_s.is_finite() && pre_test_m_s > 0.0) {
        return Err(invalid(
            "pre-test flutter speed",
            pre_test_m_s,
            "must be finite and > 0",
        ));
    }
    let density = rig.linear.density_kg_m3;
    // decimated sample time of the records (the AR roots are in it)
    let factor = ((1.0 / s.identify.sample_rate_hz) / rig.time.step_s()).round().max(1.0);
    let dt_id = factor * rig.time.step_s();
    let step = (s.up_to - s.start_fraction) * pre_test_m_s / (s.max_points - 1) as f64;
    let mut v = s.start_fraction * pre_test_m_s;
    let mut points: Vec<TestPoint> = Vec::new();
    let stopped;
    loop {
        let prev = points.last().map(|p| p.modes.clone());
        let p = test_point(rig, v, s, points.len(), prev.as_deref())?;
        let unstable = p.modes.iter().flatten().any(|m| m.damping_ratio <= 0.0);
        points.push(p);
        if unstable {
            stopped = format!("a mode identified unstable at {v:.2} m/s: the campaign stops");
            break;
        }
        if points.len() >= s.max_points {
            stopped = format!("{} test points done", s.max_points);
            break;
        }
        let mut next = v + step;
        if points.len() >= 3 {
            let c = predictions(&mut points, s, density, dt_id);
            if let Some(vp) = c.prediction().and_then(|p| p.velocity_m_s) {
                if v >= s.up_to * vp * (1.0 - 1e-3) {
                    stopped = format!(
                        "the margin left, 1 − V/V_predicted = {:.3}, is below 1 − up_to = {:.3}",
                        1.0 - v / vp,
                        1.0 - s.up_to
                    );
                    break;
                }
                next = next.min(s.up_to * vp);
            }
        }
        v = next;
    }
    let mut c = predictions(&mut points, s, density, dt_id);
    c.stopped_because = stopped;
    Ok(c)
}
