//! Modes from identified discrete poles (s = ln z / Δt), the choice of the physical ones, and their tracking
//! from one test point to the next.

use super::era::Realisation;
use nalgebra::Complex;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// One identified (or computed) mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    pub frequency_hz: f64,
    /// ζ = −Re s / |s| (negative: growing).
    pub damping_ratio: f64,
    /// Re s (1/s): negative decays.
    pub growth_rate_1_s: f64,
    /// The shape at the points (unit norm, largest entry real): what tracking compares.
    #[serde(skip)]
    pub shape: Vec<Complex<f64>>,
    /// Share of the response this mode carries (relative to the largest identified mode).
    pub participation: f64,
}

impl Mode {
    pub fn from_pole(s: Complex<f64>, shape: Vec<Complex<f64>>, participation: f64) -> Mode {
        Mode {
            frequency_hz: s.im.abs() / (2.0 * PI),
            damping_ratio: -s.re / s.norm(),
            growth_rate_1_s: s.re,
            shape: normalise(shape),
            participation,
        }
    }

    /// The continuous pole s = −ζω_n + iω_n √(1−ζ²) (upper half plane).
    pub fn pole(&self) -> Complex<f64> {
        Complex::new(self.growth_rate_1_s, 2.0 * PI * self.frequency_hz)
    }
}

fn normalise(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    let big = v.iter().cloned().max_by(|a, b| a.norm().total_cmp(&b.norm()));
    let n = v.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
    if let Some(b) = big.filter(|b| b.norm() > 0.0) {
        let phase = b / b.norm();
        v.iter_mut().for_each(|x| *x /= phase * n);
    }
    v
}

/// Modal assurance criterion |φ₁ᴴ φ₂|² / (|φ₁|² |φ₂|²) (1: the same shape).
pub fn mac(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    let dot: Complex<f64> = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let na: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let nb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    if na == 0.0 || nb == 0.0 {
        0.0
    } else {
        dot.norm_sqr() / (na * nb)
    }
}

/// Which identified poles are modes of the structure in the band: oscillatory (upper half plane), inside
/// [f_lo, f_hi], less than `max_damping` damped (noise and computational poles are heavily damped), carrying
/// at least `min_participation` of the largest one. Sorted by frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Selection {
    pub band_hz: (f64, f64),
    pub max_damping: f64,
    pub min_participation: f64,
}

pub fn physical(r: &Realisation, dt_s: f64, sel: &Selection) -> Vec<Mode> {
    let modes: Vec<(Mode, f64)> =
        r.z.iter()
            .zip(&r.shapes)
            .zip(&r.participation)
            .filter(|((z, _), _)| z.im > 0.0 && z.norm() > 0.0)
            .map(|((z, sh), p)| (Mode::from_pole(z.ln() / dt_s, sh.clone(), *p), *p))
            .filter(|(m, _)| {
                m.frequency_hz >= sel.band_hz.0 && m.frequency_hz <= sel.band_hz.1 && m.damping_ratio < sel.max_damping
            })
            .collect();
    let top = modes.iter().map(|(_, p)| *p).fold(0.0, f64::max);
    let mut out: Vec<Mode> = modes
        .into_iter()
        .filter(|(_, p)| top > 0.0 && *p >= sel.min_participation * top)
        .map(|(mut m, p)| {
            m.participation = p / top;
            m
        })
        .collect();
    out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    out
}

/// How far `c` is from continuing `previous`: the pole's relative distance |s_c − s_p| / |s_p| (not the
/// frequency's alone: on the Goland wing a 47.4 Hz mode damped ζ 0.37 was continued by a 44.0 Hz one damped
/// 0.08, 7 % in frequency and 30 % in the pole, another root), plus half the shape's 1 − MAC. None beyond
/// `max_shift`.
fn continuation(previous: &Mode, c: &Mode, max_shift: f64) -> Option<f64> {
    let sp = previous.pole();
    let shift = (c.pole() - sp).norm() / sp.norm();
    let m = if previous.shape.is_empty() || c.shape.is_empty() {
        1.0
    } else {
        mac(&previous.shape, &c.shape)
    };
    (shift <= max_shift).then_some(shift + 0.5 * (1.0 - m))
}

/// Every tracked mode's continuation among `candidates`, one candidate for one mode at most: the closest
/// pairs first. Two modes continued by one identified mode would make a pair out of one root.
pub fn track_all(previous: &[Option<Mode>], candidates: &[Mode], max_shift: f64) -> Vec<Option<Mode>> {
    let mut pairs: Vec<(usize, usize, f64)> = previous
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.as_ref().map(|p| (i, p)))
        .flat_map(|(i, p)| {
            candidates
                .iter()
                .enumerate()
                .filter_map(move |(k, c)| continuation(p, c, max_shift).map(|d| (i, k, d)))
        })
        .collect();
    pairs.sort_by(|a, b| a.2.total_cmp(&b.2));
    let mut out: Vec<Option<Mode>> = vec![None; previous.len()];
    let mut used = vec![false; candidates.len()];
    for (i, k, _) in pairs {
        if out[i].is_none() && !used[k] {
            out[i] = Some(candidates[k].clone());
            used[k] = true;
        }
    }
    out
}

/// The mode nearest in the s plane to `s` (relative distance |s_i − s| / |s|): the check of an identified
/// mode against the loop's eigenvalues.
pub fn nearest(poles: &[Complex<f64>], s: Complex<f64>) -> Option<Complex<f64>> {
    poles
        .iter()
        .filter(|p| p.im > 0.0)
        .min_by(|a, b| (*a - s).norm().total_cmp(&(*b - s).norm()))
        .cloned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pole_gives_its_frequency_and_damping() {
        let (zeta, fn_hz): (f64, f64) = (0.02, 12.0);
        let wn = 2.0 * PI * fn_hz;
        let s = Complex::new(-zeta * wn, wn * (1.0 - zeta * zeta).sqrt());
        let m = Mode::from_pole(s, vec![Complex::new(2.0, 0.0)], 1.0);
        assert!((m.damping_ratio - zeta).abs() < 1e-14);
        assert!((m.frequency_hz - fn_hz * (1.0 - zeta * zeta).sqrt()).abs() < 1e-12);
        assert!((m.pole() - s).norm() < 1e-12);
    }

    #[test]
    fn tracking_follows_the_shape_when_frequencies_cross() {
        let c = |re: f64| Complex::new(re, 0.0);
        let prev = Mode::from_pole(Complex::new(-1.0, 60.0), vec![c(1.0), c(0.0)], 1.0);
        let a = Mode::from_pole(Complex::new(-1.0, 61.0), vec![c(0.0), c(1.0)], 1.0);
        let b = Mode::from_pole(Complex::new(-1.0, 62.0), vec![c(1.0), c(0.1)], 1.0);
        let cands = [a, b.clone()];
        let prev = [Some(prev)];
        assert_eq!(track_all(&prev, &cands, 0.2)[0].as_ref(), Some(&b));
        assert!(track_all(&prev, &cands, 0.001)[0].is_none());
        assert!((mac(&[c(1.0), c(1.0)], &[c(2.0), c(2.0)]) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn one_identified_mode_continues_one_tracked_mode() {
        let at = |f: f64| Mode::from_pole(Complex::new(-1.0, 2.0 * PI * f), vec![], 1.0);
        let hz = |m: &Option<Mode>| m.as_ref().map(|m| (m.frequency_hz * 100.0).round() / 100.0);
        let prev = [Some(at(10.0)), Some(at(10.5)), None];
        // one candidate near both: the nearer one takes it, the other is lost
        let got = track_all(&prev, &[at(10.45)], 0.15);
        assert_eq!(hz(&got[1]), Some(10.45));
        assert!(got[0].is_none() && got[2].is_none());
        // two candidates: each gets its own
        let got = track_all(&prev, &[at(10.45), at(10.02)], 0.15);
        assert_eq!((hz(&got[0]), hz(&got[1])), (Some(10.02), Some(10.45)));
    }

    #[test]
    fn a_root_damped_five_times_less_is_not_the_same_mode() {
        // the Goland wing's case: 47.4 Hz at ζ 0.375, then 44.0 Hz at ζ 0.079 (7 % in frequency)
        let at = |f: f64, z: f64| {
            let w = 2.0 * PI * f / (1.0 - z * z).sqrt();
            Mode::from_pole(Complex::new(-z * w, 2.0 * PI * f), vec![], 1.0)
        };
        let prev = [Some(at(47.44, 0.375))];
        assert!(track_all(&prev, &[at(44.04, 0.079)], 0.15)[0].is_none());
        // the same damping 7 % lower in frequency is
        assert!(track_all(&prev, &[at(44.04, 0.375)], 0.15)[0].is_some());
    }
}
