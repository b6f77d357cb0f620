//! The demo's own figures: mode shapes over the candidate points with the chosen points marked and a colour
//! bar, and the panels of Table 2, Fig. 8 and Fig. 14 with the paper's numbers beside ours.

use super::plot::{lines, register_font, Series};
use anyhow::{anyhow, Result};
use dwt::placement::Candidates;
use plotters::prelude::*;
use std::path::Path;

/// Diverging blue-white-red for v in [-1, 1].
fn colour(v: f64) -> RGBColor {
    let v = v.clamp(-1.0, 1.0);
    let lerp = |a: f64, b: f64, t: f64| (a + (b - a) * t).round() as u8;
    if v < 0.0 {
        let t = -v;
        RGBColor(lerp(255.0, 33.0, t), lerp(255.0, 102.0, t), lerp(255.0, 172.0, t))
    } else {
        RGBColor(lerp(255.0, 178.0, v), lerp(255.0, 24.0, v), lerp(255.0, 43.0, v))
    }
}

/// The first `n` mode shapes (tz at every candidate, normalised to the largest |tz|) in panels, with the EfI
/// points (circles) and the spillover-aware points (crosses) marked, and one colour bar.
pub fn mode_shapes(
    path: &Path,
    title: &str,
    c: &Candidates,
    freqs_hz: &[f64],
    efi: &[u32],
    spillover: Option<&[u32]>,
    n: usize,
) -> Result<()> {
    register_font();
    let e = |e: DrawingAreaErrorKind<_>| anyhow!("{}: {e}", path.display());
    let n = n.min(c.phi.ncols()).max(1);
    let root = BitMapBackend::new(path, (1200, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(e)?;
    let (main, bar) = root.split_horizontally(1080);
    let cols = if n > 1 { 2 } else { 1 };
    let rows = n.div_ceil(cols);
    let panels = main.split_evenly((rows, cols));
    let xs: Vec<f64> = c.coordinates_m.iter().map(|p| p[0]).collect();
    let ys: Vec<f64> = c.coordinates_m.iter().map(|p| p[1]).collect();
    let lo = |v: &[f64]| v.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let (x0, x1, y0, y1) = (lo(&xs), hi(&xs), lo(&ys), hi(&ys));
    let pad = 0.06 * (x1 - x0).max(y1 - y0).max(1e-9);
    let at = |id: u32| c.node_ids.iter().position(|n| *n == id);
    for (r, area) in panels.iter().enumerate().take(n) {
        let col = c.phi.column(r);
        let m = col.amax().max(1e-300);
        let f = freqs_hz.get(r).copied().unwrap_or(f64::NAN);
        let mut chart = ChartBuilder::on(area)
            .caption(format!("mode {} ({f:.2} Hz)", r + 1), ("sans-serif", 17))
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(50)
            .build_cartesian_2d((x0 - pad)..(x1 + pad), (y0 - pad)..(y1 + pad))
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("x (m, streamwise)")
            .y_desc("y (m, span)")
            .label_style(("sans-serif", 13))
            .disable_mesh()
            .draw()
            .map_err(e)?;
        chart
            .draw_series(
                xs.iter()
                    .zip(&ys)
                    .zip(col.iter())
                    .map(|((x, y), v)| Circle::new((*x, *y), 7, colour(v / m).filled())),
            )
            .map_err(e)?;
        let mark =
            |ids: &[u32]| -> Vec<(f64, f64)> { ids.iter().filter_map(|id| at(*id)).map(|i| (xs[i], ys[i])).collect() };
        chart
            .draw_series(mark(efi).into_iter().map(|p| Circle::new(p, 11, BLACK.stroke_width(2))))
            .map_err(e)?
            .label("EfI points")
            .legend(|(x, y)| Circle::new((x + 8, y), 6, BLACK.stroke_width(2)));
        if let Some(s) = spillover {
            chart
                .draw_series(
                    mark(s)
                        .into_iter()
                        .map(|p| Cross::new(p, 9, RGBColor(0, 140, 0).stroke_width(3))),
                )
                .map_err(e)?
                .label("spillover-aware points")
                .legend(|(x, y)| Cross::new((x + 8, y), 6, RGBColor(0, 140, 0).stroke_width(3)));
        }
    }
    // colour bar: tz normalised to the largest |tz| of each mode
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(60)
        .margin_bottom(60)
        .margin_right(10)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, -1.0..1.0)
        .map_err(e)?;
    cb.configure_mesh()
        .disable_x_axis()
        .disable_mesh()
        .y_desc("tz / max |tz| (-)")
        .y_labels(9)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(e)?;
    cb.draw_series((0..200).map(|k| {
        let v0 = -1.0 + k as f64 * 0.01;
        Rectangle::new([(0.0, v0), (1.0, v0 + 0.01)], colour(v0 + 0.005).filled())
    }))
    .map_err(e)?;
    root.present()
        .map_err(|err| anyhow!("writing {}: {err}", path.display()))
}

/// A series of (x, y) markers or a line.
pub fn series(name: &str, points: Vec<(f64, f64)>, markers: bool, colour: usize) -> Series {
    Series {
        name: name.to_string(),
        points,
        markers,
        colour: Some(colour),
    }
}

pub fn xy(path: &Path, title: &str, x: &str, y: &str, s: &[Series]) -> Result<()> {
    lines(path, title, x, y, s, false, false).map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// Re and Im of a few elements of the loop's Q(ik) (mass-normalised modes: m/kg): the DLM values of the
/// truth (markers) against the minimum-state fit the loop steps (lines), over the fit's k range.
pub fn rfa_fit(
    path: &Path,
    title: &str,
    s: &dwt::pipeline::dwt_loop::LoopSetup,
    aero: &dwt::closed_loop::LoopAero,
) -> Result<()> {
    let gaf = &s.truth.gaf;
    let idx = &aero.mode_indices;
    let n = idx.len().min(2);
    // up to twice the case's own k range: the fit weighs k above it down by (k_case / k)^4
    let k_show = (2.0 * s.case_k_max).min(aero.k_max);
    let ks: Vec<(usize, f64)> = gaf
        .k
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, k)| *k <= k_show * 1.0001)
        .collect();
    let kmax = ks.iter().map(|p| p.1).fold(0.0, f64::max);
    let fine: Vec<f64> = (0..=200).map(|i| kmax * i as f64 / 200.0).collect();
    let mut out = Vec::new();
    let mut c = 0;
    for a in 0..n {
        for b in 0..n {
            let (ia, ib) = (idx[a], idx[b]);
            for (part, f) in [("Re", 0usize), ("Im", 1)] {
                let pick = |z: (f64, f64)| if f == 0 { z.0 } else { z.1 };
                out.push(series(
                    &format!("{part} Q{}{} fit", ia + 1, ib + 1),
                    fine.iter()
                        .map(|&k| {
                            let q = aero.fit.eval(k)[(a, b)];
                            (k, pick((q.re, q.im)))
                        })
                        .collect(),
                    false,
                    c,
                ));
                out.push(series(
                    &format!("{part} Q{}{} DLM", ia + 1, ib + 1),
                    ks.iter()
                        .map(|&(m, k)| (k, pick((gaf.q[0][m].re[ia][ib], gaf.q[0][m].im[ia][ib]))))
                        .collect(),
                    true,
                    c,
                ));
                c += 1;
            }
        }
    }
    xy(
        path,
        title,
        "reduced frequency k = ω b / V (-)",
        "Q_ij (m/kg, mass-normalised modes)",
        &out,
    )
}

/// Vertical error bars (x, y, half-width) as two-point line series of one colour, without legend entries.
pub fn error_bars(points: &[(f64, f64, f64)], colour: usize) -> Vec<Series> {
    points
        .iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite() && p.2.is_finite() && p.2 > 0.0)
        .map(|&(x, y, h)| series("", vec![(x, y - h), (x, y + h)], false, colour))
        .collect()
}
