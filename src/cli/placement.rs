//! `dwt place CASE`: where the j sensors/exciters go (effective independence, or points given by hand),
//! with the planform plot, the EfI values and the condition number of Φ_j.

use super::dwt_loop::PlacementKind;
use super::{output, plot, CaseArgs};
use anyhow::{anyhow, Result};
use clap::Args;
use dwt::case::loop_section::PlacementChoice;
use dwt::placement::{by_hand, efi_placement, Candidates, Placement};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

#[derive(Args)]
pub struct PlaceArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Number of points j (sensors = exciters) [default: loop.points, 4].
    #[arg(long)]
    pub points: Option<usize>,
    /// Target modes EfI resolves (the first M modes) [default: loop.modes, else min(j, aero.n_modes or all modes)].
    #[arg(long)]
    pub modes: Option<usize>,
    /// Points by hand: comma-separated node ids (overrides --points and --placement) [default: loop.nodes].
    #[arg(long, value_delimiter = ',')]
    pub nodes: Option<Vec<u32>>,
    /// [default: loop.placement, efi]
    #[arg(long, value_enum)]
    pub placement: Option<PlacementKind>,
    /// Skip the PNG.
    #[arg(long)]
    pub no_plots: bool,
}

pub fn run(args: &PlaceArgs) -> Result<()> {
    if args.points == Some(0) {
        return Err(anyhow!("--points 0: at least one point"));
    }
    let lc = args.case.load()?;
    // flags win over the case's [loop] section, as in `dwt loop` (docs/case-file.md)
    let sec = &lc.case.dwt_loop;
    // a --points or --placement flag wins over the case's nodes too: they ask for placed points
    let placed_by_flag = args.points.is_some() || args.placement.is_some();
    let (nodes, j) = sec.nodes_and_points(args.nodes.clone(), args.points, placed_by_flag);
    let kind = args.placement.unwrap_or(match sec.placement {
        PlacementChoice::Efi => PlacementKind::Efi,
        PlacementChoice::Spillover => PlacementKind::Spillover,
    });
    let model = dwt::pipeline::modal_model(&lc)?;
    let available = lc
        .case
        .aero
        .as_ref()
        .and_then(|a| a.n_modes)
        .unwrap_or(model.n_modes())
        .min(model.n_modes());
    let target_modes = args.modes.or(sec.modes).unwrap_or(j.min(available));
    if target_modes > model.n_modes() {
        return Err(anyhow!(
            "--modes {target_modes}: the structure has only {} modes",
            model.n_modes()
        ));
    }
    let mut warnings: Vec<String> = super::dwt_loop::points_remark(j, model.n_modes()).into_iter().collect();
    let (candidates, placement) = if nodes.is_none() && kind == PlacementKind::Spillover {
        // the search scores sets by the DWT loop's flutter speed: it needs the loop's truth
        let s = super::dwt_loop::setup(&lc)?;
        let p = super::dwt_loop::choose_points(&s, None, j, target_modes, kind)?;
        (s.candidates, p)
    } else {
        let candidates = dwt::pipeline::candidates(&lc, &model)?;
        let p = match &nodes {
            Some(nodes) => by_hand(&candidates, nodes, target_modes),
            None => efi_placement(&candidates, j, target_modes),
        }
        .map_err(|e| anyhow!("{e}"))?;
        (candidates, p)
    };
    for w in &warnings {
        eprintln!("dwt: warning: {w}");
    }
    let dir = output::out_dir(&args.case.out, &lc.case.case.name, "place")?;
    let mut files = vec![];
    let json = serde_json::to_value(&placement)?;
    output::write_json(&dir.join("placement.json"), &json)?;
    files.push("placement.json".to_string());
    // candidate mode shapes (tz, or the surface normal), so another code can repeat the selection
    let cand = serde_json::json!({
        "candidates": candidates.describe(),
        "node_ids": candidates.node_ids,
        "coordinates_m": candidates.coordinates_m,
        "phi_tz": (0..candidates.len()).map(|r| candidates.phi.row(r).iter().copied().collect::<Vec<f64>>()).collect::<Vec<_>>(),
    });
    output::write_json(&dir.join("candidates.json"), &cand)?;
    files.push("candidates.json".to_string());
    if !args.no_plots {
        planform_png(&dir.join("placement.png"), &lc.case.case.name, &candidates, &placement)
            .map_err(|e| anyhow!("placement.png: {e}"))?;
        files.push("placement.png".to_string());
    }
    if args.case.json {
        let mut v = json;
        v["n_candidates"] = candidates.len().into();
        v["candidates"] = candidates.describe().into();
        v["warnings"] = std::mem::take(&mut warnings).into();
        v["output_dir"] = dir.display().to_string().into();
        v["files"] = files.into();
        output::print_json(&v);
    } else {
        println!(
            "{} points by {} over the first {} modes ({} candidates, {}):",
            placement.points.len(),
            method_name(&placement),
            placement.target_modes,
            candidates.len(),
            candidates.describe()
        );
        println!("{:>4} {:>6} {:>9} {:>9} {:>8}", "", "node", "x [m]", "y [m]", "EfI");
        for (i, p) in placement.points.iter().enumerate() {
            println!(
                "{:>4} {:>6} {:>9.4} {:>9.4} {:>8.4}",
                format!("P{}", i + 1),
                p.node_id,
                p.x_m,
                p.y_m,
                p.efi
            );
        }
        println!(
            "cond(Φ_j) = {:.3}, ln det(Φ_jᵀΦ_j) = {:.3}",
            placement.cond_phi_j, placement.fisher_log_det
        );
        println!("files in {}: {}", dir.display(), files.join(", "));
    }
    Ok(())
}

/// Planform (x streamwise, y spanwise, equal scales) with every candidate and the chosen points labelled.
fn planform_png(path: &Path, name: &str, c: &Candidates, p: &Placement) -> Result<(), String> {
    plot::register_font();
    let xs: Vec<f64> = c.coordinates_m.iter().map(|v| v[0]).collect();
    let ys: Vec<f64> = c.coordinates_m.iter().map(|v| v[1]).collect();
    let (x0, x1) = (
        xs.iter().cloned().fold(f64::INFINITY, f64::min),
        xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    );
    let (y0, y1) = (
        ys.iter().cloned().fold(f64::INFINITY, f64::min),
        ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    );
    let pad = 0.08 * (x1 - x0).max(y1 - y0).max(1e-3);
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    // y (span) across, x (chord, downstream) down, as a planform is usually drawn
    let width_px = 900u32;
    let plot_h = ((x1 - x0) / (y1 - y0) * 780.0).clamp(250.0, 1100.0);
    let root = BitMapBackend::new(path, (width_px, plot_h as u32 + 120)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{name}: {} points by {} over {} modes (cond Φ_j {:.1})",
                p.points.len(),
                method_name(p),
                p.target_modes,
                p.cond_phi_j
            ),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(y0..y1, x1..x0)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("y, spanwise [m]")
        .y_desc("x, streamwise [m]")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(
            c.coordinates_m
                .iter()
                .map(|v| Circle::new((v[1], v[0]), 3, RGBColor(150, 150, 150).filled())),
        )
        .map_err(|e| e.to_string())?
        .label("candidate (tz of a free node)")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, RGBColor(150, 150, 150).filled()));
    let red = RGBColor(214, 39, 40);
    chart
        .draw_series(p.points.iter().map(|q| Circle::new((q.y_m, q.x_m), 8, red.filled())))
        .map_err(|e| e.to_string())?
        .label("chosen point")
        .legend(move |(x, y)| Circle::new((x + 10, y), 6, red.filled()));
    // labels beside the marker, on the side towards the middle of the plate so none is cut off
    let mid = 0.5 * (y0 + y1);
    let gap = 0.025 * (y1 - y0);
    for (i, q) in p.points.iter().enumerate() {
        let (h, y) = if q.y_m > mid {
            (HPos::Right, q.y_m - gap)
        } else {
            (HPos::Left, q.y_m + gap)
        };
        let style = ("sans-serif", 15)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(h, VPos::Center));
        chart
            .draw_series(std::iter::once(Text::new(
                format!("P{} (node {}, EfI {:.3})", i + 1, q.node_id, q.efi),
                (y, q.x_m),
                style,
            )))
            .map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| format!("writing {}: {e}", path.display()))
}

fn method_name(p: &Placement) -> &'static str {
    match p.method {
        dwt::placement::PlacementMethod::Efi => "effective independence",
        dwt::placement::PlacementMethod::ByHand => "hand",
        dwt::placement::PlacementMethod::Spillover => "spillover-aware search",
    }
}
