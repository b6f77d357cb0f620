//! sweep_forces.png: the amplifier voltage and every exciter's force over a whole sweep record.
//!
//! A 10 kHz record of a 5-100 Hz chirp holds ~160 000 samples per channel and thousands of
//! cycles; drawing every n-th sample through ~1000 pixel columns aliases the chirp into false
//! beats. Each channel is instead reduced to its minimum and maximum over the samples of each
//! column (the envelope a scope's peak-detect mode shows), drawn as one vertical stroke per
//! column, so every peak of the record is on the page and no beat is invented.

// The lead's new demo calls sweep_forces; until it lands nothing in the binary does.

use super::plot::{panels, Panel, RefLine, Series};
use dwt::rig::sweep::{SweepRecord, SweepSpec};
use dwt::rig::RigDesign;
use std::path::Path;

/// Columns of the envelope: a little more than the plot's pixel width, so each pixel column
/// holds the extremes of every sample that falls in it.
const COLUMNS: usize = 1200;

/// (t, min, max) per column over the samples of `x` sampled at `step_s`.
pub fn min_max_envelope(x: &[f64], step_s: f64, columns: usize) -> Vec<(f64, f64, f64)> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let columns = columns.clamp(1, n);
    (0..columns)
        .map(|c| {
            let a = c * n / columns;
            let b = ((c + 1) * n / columns).max(a + 1);
            let (lo, hi) = x[a..b]
                .iter()
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
            let t = 0.5 * (a + b - 1) as f64 * step_s;
            if lo.is_finite() {
                (t, lo, hi)
            } else {
                (t, f64::NAN, f64::NAN)
            }
        })
        .collect()
}

/// The envelope drawn as a band: its upper and lower edges, and one vertical stroke per column
/// (NaN-separated, so no stroke joins the next) filling it.
fn band(x: &[f64], step_s: f64, colour: usize) -> Vec<Series> {
    let e = min_max_envelope(x, step_s, COLUMNS);
    let line = |f: &dyn Fn(&(f64, f64, f64)) -> f64| Series {
        name: String::new(),
        points: e.iter().map(|c| (c.0, f(c))).collect(),
        markers: false,
        colour: Some(colour),
    };
    let strokes = Series {
        name: String::new(),
        points: e
            .iter()
            .flat_map(|c| [(c.0, c.1), (c.0, c.2), (f64::NAN, f64::NAN)])
            .collect(),
        markers: false,
        colour: Some(colour),
    };
    vec![line(&|c| c.1), line(&|c| c.2), strokes]
}

/// Write `path`: the drive voltage, then one panel per exciter force (N) over time (s), each the
/// min/max envelope of the whole record `rec` (sweep and tail). `design` names the case and its
/// exciters' nodes; `spec` is the sweep the record was made with (drive, band, duration).
pub fn sweep_forces(path: &Path, rec: &SweepRecord, design: &RigDesign, spec: &SweepSpec) -> Result<(), String> {
    let h = rec.step_s;
    let record_s = rec.voltage_v.len() as f64 * h;
    // Show the sweep and the tail until every force has decayed below 1 % of its peak (plus a
    // margin), not seconds of flat line; the title says how much of the record that is.
    let last_alive = rec
        .forces_n
        .iter()
        .filter_map(|f| {
            let peak = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            f.iter().rposition(|v| v.abs() > 0.01 * peak)
        })
        .max()
        .map_or(record_s, |k| k as f64 * h);
    let shown_s = (last_alive.max(spec.duration_s) * 1.1)
        .max(spec.duration_s + 0.5)
        .min(record_s);
    let n = ((shown_s / h).ceil() as usize).min(rec.voltage_v.len());
    let voltage = band(&rec.voltage_v[..n], h, 9);
    let forces: Vec<Vec<Series>> = rec
        .forces_n
        .iter()
        .enumerate()
        .map(|(i, f)| band(&f[..n.min(f.len())], h, i))
        .collect();
    let title = format!(
        "{}: {}-{} Hz sweep, {} V on amplifier {}, {} s + decay ({:.1} of {:.1} s; min/max per column of {:.0} kHz data)",
        design.name,
        spec.start_hz,
        spec.end_hz,
        spec.amplitude_v,
        spec.drive + 1,
        spec.duration_s,
        shown_s,
        record_s,
        1e-3 / h
    );
    let v_label = format!("amplifier {} [V]", spec.drive + 1);
    let mut top = Panel::new(&title, "time [s]", &v_label, &voltage);
    top.x_range = Some((0.0, shown_s));
    // Headroom above the drive for the frequency marks.
    let a = rec.voltage_v.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
    top.y_range = Some((-1.15 * a, 1.7 * a));
    // The chirp's instantaneous frequency at a few times, so a burst can be read in Hz.
    let rate = (spec.end_hz - spec.start_hz) / spec.duration_s;
    if rate.is_finite() && rate != 0.0 {
        let marks = super::plot::Axis::new(spec.start_hz.min(spec.end_hz), spec.start_hz.max(spec.end_hz), false);
        for f in marks.bold.iter().filter(|f| **f > spec.start_hz.min(spec.end_hz)) {
            top.v_lines.push(RefLine {
                value: (f - spec.start_hz) / rate,
                label: format!(" {f} Hz"),
            });
        }
    }
    let labels: Vec<String> = (0..forces.len())
        .map(|i| {
            let node = design.exciters.get(i).map(|e| e.node_id);
            match node {
                Some(id) => format!("force {} (node {id}) [N]", i + 1),
                None => format!("force {} [N]", i + 1),
            }
        })
        .collect();
    let mut list = vec![top];
    for (s, l) in forces.iter().zip(&labels) {
        let mut p = Panel::new("", "time [s]", l, s);
        p.h_lines.push(RefLine::default());
        p.v_lines.push(RefLine {
            value: spec.duration_s,
            label: " sweep ends".into(),
        });
        list.push(p);
    }
    let mut heights = vec![210];
    heights.extend(std::iter::repeat_n(190, forces.len()));
    panels(path, 1200, &heights, &list)
}

#[cfg(test)]
mod tests {
    use super::min_max_envelope;

    #[test]
    fn envelope_keeps_every_peak() {
        // 95 Hz at 10 kHz over 16 s: decimation by 40 aliases it; the envelope spans ±1 in every column.
        let x: Vec<f64> = (0..160_000)
            .map(|k| (2.0 * std::f64::consts::PI * 95.0 * k as f64 * 1e-4).sin())
            .collect();
        let e = min_max_envelope(&x, 1e-4, 1000);
        assert_eq!(e.len(), 1000);
        for c in &e {
            assert!(c.1 < -0.99 && c.2 > 0.99);
        }
    }
}
