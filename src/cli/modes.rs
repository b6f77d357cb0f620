//! `dwt modes CASE`: modal analysis of the case's structure (the `[fe]` model, or the modal
//! model file it names): frequencies, modal and effective masses, shapes (JSON/CSV), one PNG
//! contour of tz per mode, and with `--export-matrices DIR` the constrained K and M in Matrix
//! Market form with their DOF map.

use super::output::Cell;
use anyhow::{Context, Result};
use clap::Args;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::{output, plot, CaseArgs};
use dwt::structure::fe::mesh::FeModel;
use dwt::structure::fe::FeModes;
use dwt::structure::modal_model::{Component, ModalModel};

#[derive(Args)]
pub struct ModesArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Number of modes (default: structure.n_modes, else 12).
    #[arg(long)]
    pub n_modes: Option<usize>,
    /// Write K.mtx, M.mtx (Matrix Market, constrained) and dofs.csv into DIR.
    #[arg(long, value_name = "DIR")]
    pub export_matrices: Option<PathBuf>,
    /// Skip the per-mode PNG plots.
    #[arg(long)]
    pub no_plots: bool,
}

pub fn run(args: &ModesArgs) -> Result<()> {
    let mut lc = args.case.load()?;
    if let Some(n) = args.n_modes {
        lc.set_by_flag("structure.n_modes", format!("--n-modes {n}"));
    }
    let name = lc.case.case.name.clone();
    let dir = output::out_dir(&args.case.out, &name, "modes")?;
    let mut files = Vec::new();
    let mut report = serde_json::json!({ "case": name });
    let (modal, fe) = if lc.case.fe.is_some() {
        let t0 = Instant::now();
        let mut a = dwt::pipeline::fe_analysis(&lc, args.n_modes)?;
        let solve_s = t0.elapsed().as_secs_f64();
        if let Some(z) = lc.case.structure.damping_ratio {
            a.modal.modes.iter_mut().for_each(|m| m.damping_ratio = z);
        }
        let m = &a.modes;
        let eff = |d: usize| m.effective_mass_kg.iter().map(|e| e[d]).collect::<Vec<f64>>();
        report["n_nodes"] = a.case.model.nodes.len().into();
        report["n_free_dofs"] = m.assembled.dof_map.n_free().into();
        report["n_constrained_dofs"] = m.assembled.dof_map.n_constrained().into();
        report["n_auto_constrained_dofs"] = m.assembled.dof_map.n_empty().into();
        report["total_mass_kg"] = m.assembled.total_mass_kg[2].into();
        report["effective_masses_kg"] = serde_json::json!({"x": eff(0), "y": eff(1), "z": eff(2)});
        report["unit_peak_modal_masses_kg"] = (0..m.omega2.len())
            .map(|r| m.unit_peak_modal_mass_kg(r))
            .collect::<Vec<_>>()
            .into();
        report["method"] = m.method.clone().into();
        report["iterations"] = m.iterations.into();
        report["solve_time_s"] = solve_s.into();
        if let Some(mdir) = &args.export_matrices {
            let written = dwt::structure::fe::matrix_market::export(mdir, &a.case.model, &m.assembled)?;
            report["matrices"] = written
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .into();
        }
        (a.modal, Some((a.case.model, a.modes)))
    } else {
        if args.export_matrices.is_some() {
            anyhow::bail!(
                "--export-matrices needs an [fe] section; case '{name}' reads its modes from structure.modal_model"
            );
        }
        let mut m = dwt::pipeline::modal_model(&lc)?;
        if let Some(n) = args.n_modes {
            m = m.truncated(n).map_err(|e| anyhow::anyhow!("--n-modes {n}: {e}"))?;
        }
        (m, None)
    };
    report["frequencies_hz"] = modal.modes.iter().map(|m| m.frequency_hz).collect::<Vec<_>>().into();
    report["modal_masses_kg"] = modal.modes.iter().map(|m| m.modal_mass_kg).collect::<Vec<_>>().into();
    report["damping_ratios"] = modal.modes.iter().map(|m| m.damping_ratio).collect::<Vec<_>>().into();

    // Files: the modal model itself (usable as structure.modal_model), frequencies, shapes.
    let path = dir.join("modes.modal.json");
    std::fs::write(&path, modal.to_json_pretty() + "\n").with_context(|| format!("writing {}", path.display()))?;
    files.push(path.display().to_string());
    let path = dir.join("frequencies.csv");
    let eff = fe.as_ref().map(|(_, m)| m.effective_mass_kg.clone());
    output::write_csv_cells(
        &path,
        &[
            "mode",
            "frequency_hz",
            "modal_mass_kg",
            "effective_mass_x_kg",
            "effective_mass_y_kg",
            "effective_mass_z_kg",
        ]
        .map(String::from),
        modal.modes.iter().enumerate().map(|(r, m)| {
            let e = eff.as_ref().map(|e| e[r]).unwrap_or([f64::NAN; 3]);
            vec![
                Cell::from(r + 1),
                m.frequency_hz.into(),
                m.modal_mass_kg.into(),
                e[0].into(),
                e[1].into(),
                e[2].into(),
            ]
        }),
    )?;
    files.push(path.display().to_string());
    let path = dir.join("shapes.csv");
    let mut header: Vec<String> = ["mode", "node_id", "x_m", "y_m", "z_m"].map(String::from).to_vec();
    header.extend(modal.components.iter().map(|c| c.name().to_string()));
    output::write_csv_cells(
        &path,
        &header,
        modal.modes.iter().enumerate().flat_map(|(r, m)| {
            modal.nodes.iter().zip(&m.shape).map(move |(n, s)| {
                let mut row = vec![
                    Cell::from(r + 1),
                    Cell::from(n.id),
                    n.x_m.into(),
                    n.y_m.into(),
                    n.z_m.into(),
                ];
                row.extend(s.iter().map(|&v| Cell::from(v)));
                row
            })
        }),
    )?;
    files.push(path.display().to_string());
    if !args.no_plots {
        // The rig's exciter/sensor points, marked on every shape.
        let exciter_nodes: Vec<u32> = lc.case.exciters.iter().map(|e| e.node).collect();
        for r in 0..modal.n_modes() {
            let path = dir.join(format!("mode_{:02}.png", r + 1));
            plot_mode(&path, &modal, fe.as_ref(), r, &exciter_nodes)
                .map_err(|e| anyhow::anyhow!("plotting {}: {e}", path.display()))?;
            files.push(path.display().to_string());
        }
    }
    report["output_dir"] = dir.display().to_string().into();
    report["files"] = files.clone().into();
    if args.case.json {
        output::print_json(&report);
    } else {
        println!("{}: {} modes", name, modal.n_modes());
        if let Some(m) = report["method"].as_str() {
            println!("solver: {m}");
        }
        for (r, m) in modal.modes.iter().enumerate() {
            println!("  mode {:2}: {:10.4} Hz", r + 1, m.frequency_hz);
        }
        println!("files in {}", dir.display());
    }
    Ok(())
}

/// Diverging blue-white-red for v in [−1, 1].
fn colour(v: f64) -> RGBColor {
    let v = v.clamp(-1.0, 1.0);
    let (r, g, b) = if v >= 0.0 {
        (1.0, 1.0 - v, 1.0 - v)
    } else {
        (1.0 + v, 1.0 + v, 1.0)
    };
    RGBColor((255.0 * r) as u8, (255.0 * g) as u8, (255.0 * b) as u8)
}

/// Planform as `dwt place` draws it (y span across, x streamwise down) of tz: shells filled by
/// bilinear sub-cells, beams as black lines, nodes as coloured dots, the exciters ringed and
/// named, and a colour bar of tz in m per unit modal coordinate.
fn plot_mode(
    path: &Path,
    modal: &ModalModel,
    fe: Option<&(FeModel, FeModes)>,
    r: usize,
    exciters: &[u32],
) -> Result<(), String> {
    plot::register_font();
    let tz_col = modal.component_index(Component::Tz);
    let mode = &modal.modes[r];
    // tz per node id: from the FE shapes (all nodes) or the modal model.
    let tz_of: Box<dyn Fn(u32) -> f64> = match fe {
        Some((model, modes)) => {
            let idx = model.node_index().map_err(|e| e.to_string())?;
            let scale = 1.0;
            let shapes = modes.shapes.column(r).clone_owned();
            Box::new(move |id| idx.get(id).map(|p| scale * shapes[6 * p + 2]).unwrap_or(0.0))
        }
        None => {
            let col = tz_col;
            let m = modal.clone();
            Box::new(move |id| {
                let (Some(i), Some(c)) = (m.node_index(id), col) else {
                    return 0.0;
                };
                m.modes[r].shape[i][c]
            })
        }
    };
    let points: Vec<(u32, [f64; 3])> = match fe {
        Some((model, _)) => model.nodes.iter().map(|n| (n.id, n.xyz_m)).collect(),
        None => modal.nodes.iter().map(|n| (n.id, [n.x_m, n.y_m, n.z_m])).collect(),
    };
    let peak = points
        .iter()
        .map(|(id, _)| tz_of(*id).abs())
        .fold(0.0, f64::max)
        .max(1e-300);
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (_, p) in &points {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    let pad = 0.06 * (x1 - x0).max(y1 - y0).max(1e-9);
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    let bar_w = 150u32;
    let w = 1000u32;
    let h = (((w - bar_w - 90) as f64) * (x1 - x0) / (y1 - y0)).clamp(300.0, 1300.0) as u32 + 110;
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    let e = |e: plotters::drawing::DrawingAreaErrorKind<_>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let title = format!(
        "{} mode {}: {:.3} Hz, out-of-plane displacement tz (peak |tz| {} m per unit q)",
        modal.name,
        r + 1,
        mode.frequency_hz,
        if (1e-2..1e3).contains(&peak) {
            format!("{peak:.4}")
        } else {
            format!("{peak:.3e}")
        }
    );
    let (main, bar) = root
        .titled(&title, ("sans-serif", 18))
        .map_err(e)?
        .split_horizontally(w - bar_w);
    let mut chart = ChartBuilder::on(&main)
        .margin(10)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(y0..y1, x1..x0)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("y, spanwise [m]")
        .y_desc("x, streamwise [m]")
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .disable_mesh()
        .draw()
        .map_err(e)?;
    // Colour bar: tz from −peak to +peak in m per unit modal coordinate.
    let axis = plot::Axis::new(-peak, peak, false);
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(60)
        .margin_bottom(60)
        .margin_left(15)
        .margin_right(75)
        .y_label_area_size(0)
        .right_y_label_area_size(10)
        .build_cartesian_2d(0.0..1.0, plot::TickRange(axis.clone()))
        .map_err(e)?;
    let n_bar = 100;
    cb.draw_series((0..n_bar).map(|i| {
        let a = -peak + 2.0 * peak * i as f64 / n_bar as f64;
        let b = -peak + 2.0 * peak * (i + 1) as f64 / n_bar as f64;
        Rectangle::new([(0.0, a), (1.0, b)], colour(0.5 * (a + b) / peak).filled())
    }))
    .map_err(e)?;
    cb.draw_series(std::iter::once(Rectangle::new(
        [(0.0, -peak), (1.0, peak)],
        BLACK.stroke_width(1),
    )))
    .map_err(e)?;
    let font = ("sans-serif", 13).into_font().color(&BLACK);
    for t in &axis.bold {
        cb.draw_series(std::iter::once(Text::new(axis.label(*t), (1.08, *t), font.clone())))
            .map_err(e)?;
    }
    let bh = bar.dim_in_pixel().1 as i32;
    let small = ("sans-serif", 13).into_font().color(&BLACK);
    for (text, y) in [
        ("tz [m]".to_string(), 18),
        ("per unit q".to_string(), 36),
        (format!("modal mass {} kg", mode.modal_mass_kg), bh - 45),
    ] {
        bar.draw(&Text::new(text, (8, y), small.clone())).map_err(e)?;
    }
    let pos = |id: u32| {
        points
            .iter()
            .find(|(i, _)| *i == id)
            .map(|(_, p)| *p)
            .unwrap_or([0.0; 3])
    };
    if let Some((model, _)) = fe {
        let k = 6;
        let mut cells = Vec::new();
        for s in &model.shells {
            let p: Vec<[f64; 3]> = s.nodes.iter().map(|&n| pos(n)).collect();
            let v: Vec<f64> = s.nodes.iter().map(|&n| tz_of(n) / peak).collect();
            if p.len() == 4 {
                let at = |a: f64, b: f64| {
                    let n = [(1.0 - a) * (1.0 - b), a * (1.0 - b), a * b, (1.0 - a) * b];
                    let x: f64 = (0..4).map(|i| n[i] * p[i][0]).sum();
                    let y: f64 = (0..4).map(|i| n[i] * p[i][1]).sum();
                    let t: f64 = (0..4).map(|i| n[i] * v[i]).sum();
                    (x, y, t)
                };
                for i in 0..k {
                    for j in 0..k {
                        let (a0, a1) = (i as f64 / k as f64, (i + 1) as f64 / k as f64);
                        let (b0, b1) = (j as f64 / k as f64, (j + 1) as f64 / k as f64);
                        let c = at(0.5 * (a0 + a1), 0.5 * (b0 + b1)).2;
                        let poly: Vec<(f64, f64)> = [at(a0, b0), at(a1, b0), at(a1, b1), at(a0, b1)]
                            .iter()
                            .map(|q| (q.1, q.0))
                            .collect();
                        cells.push((poly, c));
                    }
                }
            } else {
                let c = v.iter().sum::<f64>() / 3.0;
                cells.push((p.iter().map(|q| (q[1], q[0])).collect(), c));
            }
        }
        chart
            .draw_series(
                cells
                    .into_iter()
                    .map(|(poly, c)| Polygon::new(poly, colour(c).filled())),
            )
            .map_err(e)?;
        // Beams: a dark outline, filled with the colour of their mean tz.
        for b in &model.beams {
            let (a, c) = (pos(b.nodes[0]), pos(b.nodes[1]));
            let v = 0.5 * (tz_of(b.nodes[0]) + tz_of(b.nodes[1])) / peak;
            let path = vec![(a[1], a[0]), (c[1], c[0])];
            chart
                .draw_series([
                    PathElement::new(path.clone(), RGBColor(60, 60, 60).stroke_width(6)),
                    PathElement::new(path, colour(v).stroke_width(3)),
                ])
                .map_err(e)?;
        }
    }
    chart
        .draw_series(
            points
                .iter()
                .map(|(id, p)| Circle::new((p[1], p[0]), 3, colour(tz_of(*id) / peak).filled().stroke_width(1))),
        )
        .map_err(e)?;
    let mid = 0.5 * (y0 + y1);
    for (i, id) in exciters.iter().enumerate() {
        if !points.iter().any(|(n, _)| n == id) {
            continue;
        }
        let q = pos(*id);
        chart
            .draw_series([
                Circle::new((q[1], q[0]), 8, BLACK.stroke_width(2)),
                Circle::new((q[1], q[0]), 2, BLACK.filled()),
            ])
            .map_err(e)?;
        let (hp, dy) = if q[1] > mid {
            (HPos::Right, -0.025 * (y1 - y0))
        } else {
            (HPos::Left, 0.025 * (y1 - y0))
        };
        let style = ("sans-serif", 14)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(hp, VPos::Center));
        chart
            .draw_series(std::iter::once(Text::new(
                format!("E{} node {id}: tz {:+.2} × peak", i + 1, tz_of(*id) / peak),
                (q[1] + dy, q[0]),
                style,
            )))
            .map_err(e)?;
    }
    root.present().map_err(|e| e.to_string())
}
