//! The campaign's figure: damping ratio of the tracked modes and the coupling pair's flutter margin against
//! speed, the identified points beside the loop's eigenvalues, the fits, the prediction and the eigen answer.

use super::plot::{panels, Panel, RefLine, Series};
use dwt::identify::campaign::{Campaign, CampaignSettings};
use dwt::identify::predict::{fitted, Abscissa, Extrapolation, Prediction};
use std::path::Path;

/// The fit at the speeds it was fitted on and on to `v_hi`: from the first of the last `last` speeds that
/// have data (`speeds`) to `v_hi`, not back below them, where a quadratic in speed bends away from points
/// it never saw. The fit's abscissa is normalised by its own last speed, which is not the campaign's last
/// when the pair or the mode was lost there.
fn curve(
    p: &Prediction,
    speeds: &[f64],
    last: usize,
    s: &CampaignSettings,
    density: f64,
    v_hi: f64,
) -> Vec<(f64, f64)> {
    let e = Extrapolation {
        abscissa: p.abscissa,
        degree: p.degree,
        last,
        reach: 2.0,
        bootstrap: 0,
        seed: s.seed,
        density_kg_m3: density,
    };
    let (Some(&v_last), Some(&v_lo)) = (speeds.last(), speeds.get(speeds.len().saturating_sub(last))) else {
        return Vec::new();
    };
    (0..=60)
        .map(|i| {
            let v = v_lo + (v_hi - v_lo) * i as f64 / 60.0;
            (v, fitted(p, &e, v_last, v))
        })
        .collect()
}

/// The speeds of the test points that have what `has` asks.
fn seen(c: &Campaign, has: impl Fn(&dwt::identify::campaign::TestPoint) -> bool) -> Vec<f64> {
    c.points.iter().filter(|t| has(t)).map(|t| t.velocity_m_s).collect()
}

/// `points` up to where they first leave `(lo, hi)`, ended on that edge: the plot would otherwise draw the
/// rest along it.
fn clipped(points: &[(f64, f64)], (lo, hi): (f64, f64)) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for &(x, y) in points {
        if (lo..=hi).contains(&y) {
            out.push((x, y));
            continue;
        }
        if let Some(&(x0, y0)) = out.last() {
            let edge = if y < lo { lo } else { hi };
            out.push((x0 + (x - x0) * (edge - y0) / (y - y0), edge));
        }
        if !out.is_empty() {
            break;
        }
    }
    out
}

pub fn plot(path: &Path, name: &str, c: &Campaign, eigen_m_s: Option<f64>, s: &CampaignSettings) -> Result<(), String> {
    let n_modes = c.points.first().map_or(0, |p| p.modes.len());
    let pred = c.prediction().and_then(|p| p.velocity_m_s);
    // the prediction's 95 % interval, drawn where it is finite and not far beyond the prediction
    let interval = c
        .prediction()
        .map(|p| p.interval_m_s)
        .filter(|iv| iv.0.is_finite() && iv.1.is_finite() && iv.1 < 1.5 * pred.unwrap_or(0.0));
    let v_hi = pred
        .unwrap_or(0.0)
        .max(eigen_m_s.unwrap_or(0.0))
        .max(interval.map_or(0.0, |iv| iv.1))
        * 1.05;
    let mut damping = Vec::new();
    for k in 0..n_modes {
        let id: Vec<(f64, f64)> = c
            .points
            .iter()
            .filter_map(|p| p.modes[k].as_ref().map(|m| (p.velocity_m_s, m.damping_ratio)))
            .collect();
        let eig: Vec<(f64, f64)> = c
            .points
            .iter()
            .filter_map(|p| p.eigen[k].as_ref().map(|m| (p.velocity_m_s, m.damping_ratio)))
            .collect();
        let f0 = c.points[0].modes[k].as_ref().map_or(f64::NAN, |m| m.frequency_hz);
        damping.push(Series {
            name: format!("mode {} ({f0:.1} Hz) identified", k + 1),
            points: id,
            markers: true,
            colour: Some(k),
        });
        damping.push(Series {
            name: format!("mode {} loop eigenvalues", k + 1),
            points: eig,
            markers: false,
            colour: Some(k),
        });
    }
    let density = c.density_kg_m3;
    if let Some(p) = &c.damping_speed {
        if p.abscissa == Abscissa::Speed && !p.coefficients.is_empty() {
            damping.push(Series {
                // the damping method's own mode (the margin's pair can be another), in that mode's colour
                name: format!("damping fit, mode {}", c.damping_mode + 1),
                // the damping fit: the mode's ζ through its last 5 points
                points: curve(p, &seen(c, |t| t.modes[c.damping_mode].is_some()), 5, s, density, v_hi),
                markers: false,
                colour: Some(c.damping_mode),
            });
        }
    }
    let mut margin: Vec<Series> = vec![Series {
        name: "ZW flutter margin (scaled)".into(),
        points: {
            let scale = c
                .points
                .iter()
                .flat_map(|p| p.zw_margin.iter())
                .map(|x| x.abs())
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE);
            c.points
                .iter()
                .filter(|p| !p.zw_margin.is_empty())
                .map(|p| {
                    (
                        p.velocity_m_s,
                        p.zw_margin.iter().sum::<f64>() / p.zw_margin.len() as f64 / scale,
                    )
                })
                .collect()
        },
        markers: true,
        colour: Some(5),
    }];
    if let Some(p) = c.margin.as_ref().filter(|p| !p.coefficients.is_empty()) {
        margin.push(Series {
            name: "ZW margin fit (linear in q)".into(),
            // the margin: linear in q through its last 3 points
            points: curve(p, &seen(c, |t| !t.zw_margin.is_empty()), 3, s, density, v_hi),
            markers: false,
            colour: Some(6),
        });
    }
    let mut v_lines = Vec::new();
    if let Some(v) = pred {
        v_lines.push(RefLine {
            value: v,
            label: format!("predicted {v:.1}"),
        });
    }
    if let Some(e) = eigen_m_s {
        // two lines closer than the labels' width share one label, which would otherwise overprint
        let near = pred.filter(|v| (v - e).abs() < 0.06 * v_hi);
        if let (Some(v), Some(first)) = (near, v_lines.first_mut()) {
            first.label = format!("predicted {v:.1}, eigen {e:.1}");
        }
        v_lines.push(RefLine {
            value: e,
            label: if near.is_some() {
                String::new()
            } else {
                format!("eigen {e:.1}")
            },
        });
    }
    let title = format!(
        "{name}: flutter test campaign ({}, {:.0} % noise, method {})",
        format!("{:?}", s.excitation).to_lowercase(),
        100.0 * s.sensor_noise,
        format!("{:?}", s.method).to_lowercase()
    );
    // the axis spans the measured and eigenvalue damping (and ζ = 0): a fit extrapolated past the onset
    // would otherwise squash the points into a line
    let (lo, hi) = damping
        .iter()
        .filter(|d| !d.name.starts_with("damping fit"))
        .flat_map(|d| d.points.iter().map(|p| p.1))
        .filter(|z| z.is_finite())
        .fold((0.0f64, 0.0f64), |(lo, hi), z| (lo.min(z), hi.max(z)));
    let pad = 0.15 * (hi - lo).max(1e-3);
    let range = (lo - pad, hi + pad);
    for d in damping.iter_mut().filter(|d| d.name.starts_with("damping fit")) {
        d.points = clipped(&d.points, range);
    }
    let mut p1 = Panel::new(&title, "flow velocity (m/s)", "damping ratio ζ", &damping);
    p1.h_lines = vec![RefLine {
        value: 0.0,
        label: String::new(),
    }];
    p1.v_lines = v_lines.clone();
    p1.y_range = Some(range);
    p1.x_range = Some((0.0f64.max(c.points[0].velocity_m_s * 0.9), v_hi));
    let mut p2 = Panel::new("", "flow velocity (m/s)", "ZW margin / max", &margin);
    p2.h_lines = p1.h_lines.clone();
    // the lower panel's lines unlabelled (the upper names them) but for the interval's
    p2.v_lines = v_lines
        .into_iter()
        .map(|l| RefLine {
            value: l.value,
            label: String::new(),
        })
        .collect();
    if let Some((lo, hi)) = interval {
        p2.v_lines.push(RefLine {
            value: lo,
            label: format!("95 % interval {lo:.1}-{hi:.1}"),
        });
        p2.v_lines.push(RefLine {
            value: hi,
            label: String::new(),
        });
    }
    p2.x_range = p1.x_range;
    panels(path, 1100, &[520, 300], &[p1, p2])
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_fit_leaving_the_axis_ends_on_its_edge() {
        let pts = [(0.0, -5.0), (1.0, 0.0), (2.0, 1.0), (3.0, 3.0), (4.0, 9.0)];
        assert_eq!(
            super::clipped(&pts, (-1.0, 2.0)),
            vec![(1.0, 0.0), (2.0, 1.0), (2.5, 2.0)]
        );
    }
}
