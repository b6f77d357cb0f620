//! PNG plots (plotters, bitmap backend, DejaVu Sans compiled in so no system fonts are needed).
//!
//! The ticks are our own rather than plotters' defaults: a log axis is drawn as a linear axis in
//! log10 of the value, with ticks at decades (or 1-2-5 / 1..9 multiples when the axis spans less
//! than three decades), so every log axis has several legible labels. Legends sit in a strip
//! right of the plot, never over the curves, and list only series that have something drawn.
//! A non-finite point in a series breaks its line (a gap, not a jump across it).

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();
const FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

pub fn register_font() {
    FONT.call_once(|| {
        // DejaVu Sans is a valid font; a failure here would only lose the labels.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT_BYTES);
    });
}

pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Draw markers instead of a line (measured or simulated points over a model curve).
    pub markers: bool,
    /// Palette index; None takes the series' position (markers reuse their model line's colour).
    pub colour: Option<usize>,
}

/// The line series, and a marker at each of their points (where the values were computed; the lines only
/// join them). The markers carry no legend entry.
pub fn with_point_markers(mut series: Vec<Series>) -> Vec<Series> {
    let marks: Vec<Series> = series
        .iter()
        .filter(|r| !r.markers)
        .map(|r| Series {
            name: String::new(),
            points: r.points.clone(),
            markers: true,
            colour: r.colour,
        })
        .collect();
    series.extend(marks);
    series
}

pub fn colour(i: usize) -> RGBColor {
    const C: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
        RGBColor(188, 189, 34),
        RGBColor(80, 80, 80),
    ];
    C[i % C.len()]
}

type PlotResult = Result<(), String>;

const TICK_FONT: u32 = 15;
const LEGEND_FONT: u32 = 14;

/// One axis in plot coordinates (log10 of the value on a log axis) with its ticks.
#[derive(Clone, Debug)]
pub struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    pub bold: Vec<f64>,
    pub light: Vec<f64>,
    /// Linear tick step (for the label precision); 0 on a log axis.
    step: f64,
}

fn nice_step(raw: f64) -> f64 {
    let e = raw.log10().floor();
    let m = raw / 10f64.powf(e);
    let n = if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 2.5 {
        2.5
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    };
    n * 10f64.powf(e)
}

impl Axis {
    /// An axis over [lo, hi] in value space (positive on a log axis).
    pub fn new(lo: f64, hi: f64, log: bool) -> Axis {
        if log {
            Self::log_axis(lo.log10(), hi.log10())
        } else {
            Self::linear(lo, hi)
        }
    }

    fn linear(lo: f64, hi: f64) -> Axis {
        Self::linear_with(lo, hi, false)
    }

    /// `integer`: the data are whole numbers (point counts, seeds): no fractional ticks.
    fn linear_with(lo: f64, hi: f64, integer: bool) -> Axis {
        Self::linear_step(lo, hi, nice_step((hi - lo) / 7.0), integer)
    }

    /// A linear axis with ticks every `step`.
    pub fn linear_step(lo: f64, hi: f64, step: f64, integer: bool) -> Axis {
        let mut step = step;
        if integer {
            step = step.max(1.0).round();
        }
        let light_step = step
            / if (step / 10f64.powf(step.log10().floor()) - 2.0).abs() < 1e-9 {
                4.0
            } else {
                5.0
            };
        let ticks = |s: f64| -> Vec<f64> {
            let k0 = (lo / s - 1e-9).ceil() as i64;
            let k1 = (hi / s + 1e-9).floor() as i64;
            (k0..=k1).map(|k| k as f64 * s).collect()
        };
        Axis {
            lo,
            hi,
            log: false,
            bold: ticks(step),
            light: ticks(light_step),
            step,
        }
    }

    fn log_axis(lo: f64, hi: f64) -> Axis {
        let d0 = lo.floor() as i32;
        let d1 = hi.ceil() as i32;
        let within = |v: f64| v >= lo - 1e-9 && v <= hi + 1e-9;
        let multiples = |ms: &[f64]| -> Vec<f64> {
            (d0..=d1)
                .flat_map(|d| ms.iter().map(move |m| (m * 10f64.powi(d)).log10()))
                .filter(|v| within(*v))
                .collect()
        };
        let decades = multiples(&[1.0]);
        let bold = if decades.len() >= 4 {
            let every = decades.len().div_ceil(8);
            decades
                .iter()
                .copied()
                .filter(|v| (v.round() as i64).rem_euclid(every as i64) == 0)
                .collect()
        } else {
            let b = multiples(&[1.0, 2.0, 5.0]);
            if b.len() >= 4 {
                b
            } else {
                multiples(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
            }
        };
        let light = if hi - lo <= 9.0 {
            multiples(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
        } else {
            decades
        };
        Axis {
            lo,
            hi,
            log: true,
            bold,
            light,
            step: 0.0,
        }
    }

    /// The axis over the finite values of `series` along x (axis 0) or y (axis 1), padded.
    fn of(series: &[&Series], axis: usize, log: bool) -> Axis {
        let vals: Vec<f64> = series
            .iter()
            .flat_map(|s| s.points.iter().map(move |p| if axis == 0 { p.0 } else { p.1 }))
            .filter(|v| v.is_finite() && (!log || *v > 0.0))
            .collect();
        let lo = vals.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let integer = !vals.is_empty() && vals.iter().all(|v| v.fract() == 0.0 && v.abs() < 1e9);
        Self::padded(lo, hi, log, axis == 0, integer)
    }

    fn padded(lo: f64, hi: f64, log: bool, tight: bool, integer: bool) -> Axis {
        if !lo.is_finite() || !hi.is_finite() {
            return Axis::new(if log { 1e-3 } else { 0.0 }, 1.0, log);
        }
        if log {
            let (mut l, mut h) = (lo.log10(), hi.log10());
            if h - l < 0.3 {
                let c = 0.5 * (l + h);
                l = c - 0.3;
                h = c + 0.3;
            } else if !tight {
                let pad = 0.04 * (h - l);
                l -= pad;
                h += pad;
            }
            Self::log_axis(l, h)
        } else {
            let (mut l, mut h) = (lo, hi);
            if h - l <= 1e-12 * l.abs().max(h.abs()).max(1e-300) {
                let d = if l == 0.0 { 1.0 } else { 0.1 * l.abs() };
                l -= d;
                h += d;
            } else if !tight || integer {
                let pad = 0.05 * (h - l);
                l -= pad;
                h += pad;
            }
            Self::linear_with(l, h, integer)
        }
    }

    /// Map a value to plot coordinates (NaN for a non-positive value on a log axis).
    pub fn to_plot(&self, v: f64) -> f64 {
        if self.log {
            if v > 0.0 {
                v.log10()
            } else {
                f64::NAN
            }
        } else {
            v
        }
    }

    /// The label of a tick at plot coordinate `v`.
    pub fn label(&self, v: f64) -> String {
        if self.log {
            log_label(10f64.powf(v))
        } else {
            linear_label(v, self.step, self.lo.abs().max(self.hi.abs()))
        }
    }
}

/// A linear plotters coordinate over an [`Axis`] with its own key points.
pub struct TickRange(pub Axis);

impl Ranged for TickRange {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let a = &self.0;
        let t = if a.hi > a.lo { (v - a.lo) / (a.hi - a.lo) } else { 0.5 };
        let t = t.clamp(-10.0, 11.0);
        limit.0 + ((limit.1 - limit.0) as f64 * t).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.0.light.clone()
        } else {
            self.0.bold.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.0.lo..self.0.hi
    }
}

fn superscript(n: i32) -> String {
    const S: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        s.push(S[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// 0.02, 0.5, 1, 20, 1000; 10⁵, 2×10⁻⁴ outside [10⁻³, 10⁵).
fn log_label(x: f64) -> String {
    let e = x.log10().floor() as i32;
    let m = (x / 10f64.powi(e) * 100.0).round() / 100.0;
    let (m, e) = if m >= 10.0 { (m / 10.0, e + 1) } else { (m, e) };
    if (-3..5).contains(&e) {
        let decimals = (-e).max(0) as usize + if (m - m.round()).abs() > 1e-6 { 1 } else { 0 };
        format!("{:.*}", decimals, x)
    } else if (m - 1.0).abs() < 1e-6 {
        format!("10{}", superscript(e))
    } else {
        format!("{}×10{}", m, superscript(e))
    }
}

fn linear_label(v: f64, step: f64, scale: f64) -> String {
    if v.abs() < 1e-9 * step.max(1e-300) {
        return "0".into();
    }
    let se = step.log10().floor() as i32;
    if scale >= 1e6 || (scale < 1e-3 && scale > 0.0) {
        let e = scale.log10().floor() as i32;
        let digits = (e - se).max(0) as usize + usize::from((step / 10f64.powi(se) - 2.5).abs() < 1e-9);
        let m = v / 10f64.powi(e);
        return format!("{:.*}×10{}", digits, m, superscript(e));
    }
    let mant = step / 10f64.powi(se);
    let mut decimals = (-se).max(0) as usize;
    if (mant - 2.5).abs() < 1e-9 {
        decimals += 1;
    }
    format!("{:.*}", decimals, v)
}

/// A horizontal or vertical reference line (value in data units) with an optional label.
#[derive(Clone, Debug, Default)]
pub struct RefLine {
    pub value: f64,
    pub label: String,
}

/// One panel: its series and axes.
pub struct Panel<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: &'a [Series],
    pub log_x: bool,
    pub log_y: bool,
    /// Fixed axis ranges in data units instead of the data's extent.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// Reference lines: y = value (e.g. g = 0) and x = value (e.g. the flutter speed).
    pub h_lines: Vec<RefLine>,
    pub v_lines: Vec<RefLine>,
    /// A fixed linear y tick step (90° for phase) instead of the automatic one.
    pub y_step: Option<f64>,
}

impl<'a> Panel<'a> {
    pub fn new(title: &'a str, x_label: &'a str, y_label: &'a str, series: &'a [Series]) -> Self {
        Panel {
            title,
            x_label,
            y_label,
            series,
            log_x: false,
            log_y: false,
            x_range: None,
            y_range: None,
            h_lines: Vec::new(),
            v_lines: Vec::new(),
            y_step: None,
        }
    }

    pub fn log(mut self, log_x: bool, log_y: bool) -> Self {
        self.log_x = log_x;
        self.log_y = log_y;
        self
    }
}

/// A legend row: name, colour, markers.
type Entry = (String, RGBColor, bool);

/// The legend entries of a panel: named series with at least one drawable point.
fn legend_entries(series: &[Series], x: &Axis, y: &Axis) -> Vec<Entry> {
    series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.name.is_empty())
        .filter(|(_, s)| {
            s.points.iter().any(|p| {
                let (a, b) = (x.to_plot(p.0), y.to_plot(p.1));
                a.is_finite() && b.is_finite() && a >= x.lo && a <= x.hi && b >= y.lo && b <= y.hi
            })
        })
        .map(|(i, s)| (s.name.clone(), colour(s.colour.unwrap_or(i)), s.markers))
        .collect()
}

fn legend_width(panels: &[Panel]) -> u32 {
    let longest = panels
        .iter()
        .flat_map(|p| p.series.iter().map(|s| s.name.chars().count()))
        .max()
        .unwrap_or(0);
    if longest == 0 {
        0
    } else {
        (longest as u32 * 7 + 50).clamp(100, 320)
    }
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[Entry],
    top: i32,
) -> PlotResult {
    let e = |e: plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let font = ("sans-serif", LEGEND_FONT).into_font().color(&BLACK);
    let row = 20;
    for (k, (name, c, markers)) in entries.iter().enumerate() {
        let c = *c;
        let y = top + row * k as i32;
        if *markers {
            area.draw(&Circle::new((20, y), 4, c.filled())).map_err(e)?;
        } else {
            area.draw(&PathElement::new(vec![(6, y), (34, y)], c.stroke_width(3)))
                .map_err(e)?;
        }
        area.draw(&Text::new(name.clone(), (42, y - 8), font.clone()))
            .map_err(e)?;
    }
    Ok(())
}

/// Split a polyline at non-finite points.
fn segments(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for p in points {
        if p.0.is_finite() && p.1.is_finite() {
            out.last_mut().expect("never empty").push(*p);
        } else if !out.last().expect("never empty").is_empty() {
            out.push(Vec::new());
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    p: &Panel,
    x: &Axis,
    y: &Axis,
    y_area: u32,
    legend_w: u32,
    legend: &[Entry],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let e = |e: plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (w, _) = area.dim_in_pixel();
    let (plot_area, legend_area) = area.split_horizontally(w.saturating_sub(legend_w));
    let mut b = ChartBuilder::on(&plot_area);
    b.margin(10).x_label_area_size(48).y_label_area_size(y_area);
    let (xr, yr) = (TickRange(x.clone()), TickRange(y.clone()));
    let mut chart = b.build_cartesian_2d(xr, yr).map_err(e)?;
    let (xa, ya) = (x.clone(), y.clone());
    chart
        .configure_mesh()
        .x_desc(p.x_label)
        .y_desc(p.y_label)
        .x_label_formatter(&|v| xa.label(*v))
        .y_label_formatter(&|v| ya.label(*v))
        .label_style(("sans-serif", TICK_FONT))
        .axis_desc_style(("sans-serif", 16))
        .bold_line_style(BLACK.mix(0.22))
        .light_line_style(BLACK.mix(0.06))
        .draw()
        .map_err(e)?;
    let grey = RGBColor(90, 90, 90);
    for h in &p.h_lines {
        let v = y.to_plot(h.value);
        if v.is_finite() && v >= y.lo && v <= y.hi {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x.lo, v), (x.hi, v)],
                    grey.stroke_width(1),
                )))
                .map_err(e)?;
            if !h.label.is_empty() {
                chart
                    .draw_series(std::iter::once(Text::new(
                        h.label.clone(),
                        (x.lo + 0.01 * (x.hi - x.lo), v),
                        ("sans-serif", 13)
                            .into_font()
                            .color(&grey)
                            .pos(Pos::new(HPos::Left, VPos::Bottom)),
                    )))
                    .map_err(e)?;
            }
        }
    }
    for l in &p.v_lines {
        let v = x.to_plot(l.value);
        if v.is_finite() && v >= x.lo && v <= x.hi {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(v, y.lo), (v, y.hi)],
                    grey.stroke_width(1),
                )))
                .map_err(e)?;
            if !l.label.is_empty() {
                chart
                    .draw_series(std::iter::once(Text::new(
                        l.label.clone(),
                        (v, y.hi),
                        ("sans-serif", 13).into_font().color(&grey),
                    )))
                    .map_err(e)?;
            }
        }
    }
    for (i, s) in p.series.iter().enumerate() {
        let c = colour(s.colour.unwrap_or(i));
        let pts: Vec<(f64, f64)> = s.points.iter().map(|q| (x.to_plot(q.0), y.to_plot(q.1))).collect();
        if s.markers {
            chart
                .draw_series(
                    pts.iter()
                        .filter(|q| q.0.is_finite() && q.1.is_finite())
                        .map(|q| Circle::new(*q, 3, c.filled())),
                )
                .map_err(e)?;
        } else {
            for seg in segments(&pts) {
                // A dense line turns sharply from pixel to pixel, where a 2 px stroke's miter
                // joins spike far beyond the data; 1 px has no joins.
                let w = if seg.len() > 600 { 1 } else { 2 };
                chart.draw_series(LineSeries::new(seg, c.stroke_width(w))).map_err(e)?;
            }
        }
    }
    if legend_w > 0 && !legend.is_empty() {
        let top = 25;
        draw_legend(&legend_area, legend, top)?;
    }
    Ok(())
}

/// The shared x axis of panels: the union of their data (or the first fixed range).
fn shared_x(panels: &[Panel]) -> Axis {
    if let Some((a, b)) = panels.iter().find_map(|p| p.x_range) {
        return Axis::new(a, b, panels[0].log_x);
    }
    let all: Vec<&Series> = panels.iter().flat_map(|p| p.series.iter()).collect();
    Axis::of(&all, 0, panels.first().is_some_and(|p| p.log_x))
}

/// Panels stacked vertically over one x axis, each `heights[i]` pixels high, `width` wide.
pub fn panels(path: &Path, width: u32, heights: &[u32], panels: &[Panel]) -> PlotResult {
    register_font();
    let total: u32 = heights.iter().sum();
    let root = BitMapBackend::new(path, (width, total)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let x = shared_x(panels);
    let ys: Vec<Axis> = panels
        .iter()
        .map(|p| match (p.y_range, p.y_step) {
            (Some((a, b)), Some(st)) if !p.log_y => Axis::linear_step(a, b, st, false),
            (Some((a, b)), _) => Axis::new(a, b, p.log_y),
            (None, _) => Axis::of(&p.series.iter().collect::<Vec<_>>(), 1, p.log_y),
        })
        .collect();
    // One legend, right of the first panel: every named series drawn in any panel, once.
    let mut legend: Vec<Entry> = Vec::new();
    for (p, y) in panels.iter().zip(&ys) {
        for en in legend_entries(p.series, &x, y) {
            if !legend.iter().any(|l| l.0 == en.0 && l.2 == en.2) {
                legend.push(en);
            }
        }
    }
    let lw = legend_width(panels);
    // The widest tick label of any panel sets every panel's label area, so the x axes align.
    let longest_y = ys
        .iter()
        .flat_map(|y| y.bold.iter().map(|v| y.label(*v).chars().count()))
        .max()
        .unwrap_or(3);
    let y_area = (longest_y as u32 * 9 + 40).max(60);
    let mut rest = root.clone();
    for (i, ((p, h), y)) in panels.iter().zip(heights).zip(&ys).enumerate() {
        let (a, b) = rest.split_vertically(*h);
        // The title spans the whole width (legend strip too), its font shrunk until it fits.
        let a = if p.title.is_empty() {
            a
        } else {
            let chars = p.title.chars().count().max(1) as f64;
            let size = (((width as f64 - 30.0) / (0.56 * chars)).floor() as u32).clamp(11, 19);
            a.titled(p.title, ("sans-serif", size)).map_err(|e| e.to_string())?
        };
        draw_panel(&a, p, &x, y, y_area, lw, if i == 0 { &legend } else { &[] })?;
        rest = b;
    }
    root.present().map_err(|e| format!("writing {}: {e}", path.display()))
}

/// One chart of x-y series.
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
    log_y: bool,
) -> PlotResult {
    panels(
        path,
        1100,
        &[620],
        &[Panel::new(title, x_label, y_label, series).log(log_x, log_y)],
    )
}

/// Magnitude (log) over phase, sharing a log frequency axis.
pub fn bode(path: &Path, title: &str, unit: &str, magnitude: &[Series], phase_deg: &[Series]) -> PlotResult {
    let mag_label = format!("|H| [{unit}]");
    let mut ph = Panel::new("", "frequency [Hz]", "phase [deg]", phase_deg).log(true, false);
    ph.y_range = Some((-180.0, 180.0));
    ph.y_step = Some(90.0);
    panels(
        path,
        1100,
        &[540, 380],
        &[
            Panel::new(title, "frequency [Hz]", &mag_label, magnitude).log(true, true),
            ph,
        ],
    )
}

/// Two panels over one x axis (V-g over V-f diagrams).
pub fn stacked(
    path: &Path,
    title: &str,
    x_label: &str,
    top: (&str, &[Series]),
    bottom: (&str, &[Series]),
) -> PlotResult {
    panels(
        path,
        1100,
        &[470, 450],
        &[
            Panel::new(title, x_label, top.0, top.1),
            Panel::new("", x_label, bottom.0, bottom.1),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_axis_has_several_ticks() {
        for (lo, hi) in [(0.02, 1.02), (0.07, 2.05), (0.002, 1e8), (0.5, 0.9), (3.0, 40.0)] {
            let a = Axis::new(lo, hi, true);
            assert!(a.bold.len() >= 3, "{lo}..{hi}: {:?}", a.bold);
            let labels: Vec<String> = a.bold.iter().map(|v| a.label(*v)).collect();
            let mut d = labels.clone();
            d.dedup();
            assert_eq!(d.len(), labels.len(), "{labels:?}");
        }
        assert_eq!(log_label(0.02), "0.02");
        assert_eq!(log_label(1000.0), "1000");
        assert_eq!(log_label(1e6), "10⁶");
        assert_eq!(log_label(2e-5), "2×10⁻⁵");
    }

    #[test]
    fn linear_labels() {
        let a = Axis::new(-0.7, 0.45, false);
        let labels: Vec<String> = a.bold.iter().map(|v| a.label(*v)).collect();
        assert!(labels.contains(&"0".to_string()), "{labels:?}");
        assert!(!labels.iter().any(|l| l == "-0.0" || l == "-0"));
    }
}
