//! `dwt flutter`: the reference flutter solution of a case (p-k, k, state space at each Mach
//! number of `[flutter]`), its V-g / V-f tables (CSV, JSON) and diagrams (PNG).

use super::output::{out_dir, print_json, progress_bar, write_csv_cells, write_json, Cell};
use super::plot::{panels, Panel, RefLine, Series};
use super::CaseArgs;
use anyhow::Result;
use clap::Args;
use dwt::flutter::{Crossing, Method, MethodResult};
use serde_json::{json, Value};
use std::sync::Mutex;

#[derive(Args, Clone)]
pub struct FlutterArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Only these methods; default: flutter.methods.
    #[arg(long = "method", value_name = "METHOD", value_enum)]
    pub methods: Vec<MethodArg>,
    /// Skip the PNG diagrams.
    #[arg(long)]
    pub no_plots: bool,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum MethodArg {
    #[value(name = "pk")]
    Pk,
    #[value(name = "k")]
    K,
    #[value(name = "state_space")]
    StateSpace,
}

impl MethodArg {
    fn name(self) -> &'static str {
        match self {
            MethodArg::Pk => "pk",
            MethodArg::K => "k",
            MethodArg::StateSpace => "state_space",
        }
    }
}

pub fn run(args: &FlutterArgs) -> Result<()> {
    let mut sets = args.case.sets.clone();
    if !args.methods.is_empty() {
        // a case without [flutter] says so, rather than "--set flutter.methods: missing field"
        let plain = args.case.load()?;
        dwt::case::flutter_section::validate(&plain)?;
        let list: Vec<String> = args.methods.iter().map(|m| format!("\"{}\"", m.name())).collect();
        sets.push(format!("flutter.methods=[{}]", list.join(", ")));
    }
    let lc = args.case.load_with(&sets)?;
    let bar = Mutex::new(None::<(String, indicatif::ProgressBar)>);
    let progress = |label: &str, done: usize, total: usize| {
        let mut b = bar.lock().unwrap_or_else(|e| e.into_inner());
        if b.as_ref().is_none_or(|(l, _)| l != label) {
            if let Some((_, old)) = b.take() {
                old.finish_and_clear();
            }
            *b = Some((label.to_string(), progress_bar(total as u64, label)));
        }
        if let Some((_, pb)) = b.as_ref() {
            pb.set_position(done as u64);
        }
    };
    let run = dwt::pipeline::flutter(&lc, &progress)?;
    if let Some((_, pb)) = bar.lock().unwrap_or_else(|e| e.into_inner()).take() {
        pb.finish_and_clear();
    }
    let dir = out_dir(&args.case.out, &lc.case.case.name, "flutter")?;
    let report = &run.report;
    write_json(&dir.join("flutter.json"), &serde_json::to_value(report)?)?;
    // the inputs it was solved from, so another code can repeat the solution
    write_json(&dir.join("structure.json"), &serde_json::to_value(&run.structure)?)?;
    write_json(&dir.join("gaf.json"), &serde_json::to_value(&run.gaf)?)?;
    let mut files = vec![
        "flutter.json".to_string(),
        "structure.json".to_string(),
        "gaf.json".to_string(),
    ];
    for r in &report.results {
        let stem = format!("vg_{}_M{}", r.method.name(), r.mach);
        write_table(&dir.join(format!("{stem}.csv")), r)?;
        files.push(format!("{stem}.csv"));
        if !args.no_plots {
            write_diagram(&dir.join(format!("{stem}.png")), r, &lc.case.case.name)?;
            files.push(format!("{stem}.png"));
        }
    }
    files.extend(write_summary(
        &dir,
        &report.results,
        !args.no_plots,
        &lc.case.case.name,
    )?);
    let head = &report.results[0];
    let freqs = &report.vacuum_frequencies_hz;
    let mut summary = json!({
        "case": lc.case.case.name,
        "method": head.method.name(),
        "mach": head.mach,
        "flutter_speed_m_s": head.flutter.as_ref().map(|f| f.velocity_m_s),
        "flutter_frequency_hz": head.flutter.as_ref().map(|f| f.frequency_hz),
        "flutter_reduced_frequency": head.flutter.as_ref().map(|f| f.reduced_frequency),
        "flutter_density_kg_m3": head.flutter.as_ref().map(|f| f.density_kg_m3),
        "mechanism": head.flutter.as_ref().map(|f| mechanism(f, freqs)),
        "divergence_speed_m_s": head.divergence.as_ref().and_then(|d| d.velocity_m_s),
        "gaf_method": report.gaf_method,
        "b_ref_m": report.b_ref_m,
        "n_modes": report.n_modes,
        "vacuum_frequencies_hz": freqs,
        "results": report.results.iter().map(|r| result_json(r, freqs)).collect::<Vec<_>>(),
        "agreement": agreement(&report.results),
        "cross_check": cross_check(&report.results),
        "timing_s": {"modes": run.timing_s[0], "aero": run.timing_s[1], "flutter": run.timing_s[2]},
        "case_warnings": lc.warnings,
        "output_dir": dir.display().to_string(),
        "files": files,
    });
    if head.flutter.is_none() {
        summary["no_flutter"] = head.summary().into();
    }
    // each method's warnings once (an undamped structure is said by every method), then the cross-check's
    let mut warnings: Vec<String> = run
        .structure
        .build()
        .ok()
        .and_then(|st| dwt::flutter::crossings::undamped_warning(&st))
        .into_iter()
        .collect();
    for w in report
        .results
        .iter()
        .flat_map(|r| &r.warnings)
        .chain(cross_check(&report.results).iter())
    {
        if !warnings.contains(w) {
            warnings.push(w.clone());
        }
    }
    for w in &warnings {
        eprintln!("dwt: warning: {w}");
    }
    summary["warnings"] = json!(warnings);
    if args.case.json {
        print_json(&summary);
    } else {
        print_text(&lc.case.case.name, &run, &dir, &files);
    }
    Ok(())
}

/// "mode 2 (18.0 Hz) with mode 1 (5.25 Hz)" and the participation shares.
fn mechanism(f: &Crossing, freqs: &[f64]) -> Value {
    let mut share: Vec<(usize, f64)> = f.participation.iter().cloned().enumerate().collect();
    share.sort_by(|a, b| b.1.total_cmp(&a.1));
    let top: Vec<Value> = share
        .iter()
        .take(3)
        .map(|(m, p)| json!({"mode": m + 1, "frequency_hz": freqs[*m], "share": p}))
        .collect();
    let text = match f.nearest_branch_mode {
        Some(o) => format!(
            "branch of mode {} ({:.2} Hz) coalescing with the branch of mode {} ({:.2} Hz); eigenvector {}",
            f.mode,
            freqs[f.mode - 1],
            o,
            freqs[o - 1],
            share
                .iter()
                .take(3)
                .map(|(m, p)| format!("{:.0} % mode {}", 100.0 * p, m + 1))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        None => format!("single branch of mode {}", f.mode),
    };
    json!({"flutter_branch_mode": f.mode, "nearest_branch_mode": f.nearest_branch_mode, "participation": top, "text": text})
}

fn result_json(r: &MethodResult, freqs: &[f64]) -> Value {
    json!({
        "method": r.method.name(),
        "mach": r.mach,
        "atmosphere": r.atmosphere,
        "flutter_speed_m_s": r.flutter.as_ref().map(|f| f.velocity_m_s),
        "flutter_frequency_hz": r.flutter.as_ref().map(|f| f.frequency_hz),
        "flutter_reduced_frequency": r.flutter.as_ref().map(|f| f.reduced_frequency),
        "flutter_mode": r.flutter.as_ref().map(|f| f.mode),
        "mechanism": r.flutter.as_ref().map(|f| mechanism(f, freqs)),
        "summary": r.summary(),
        "crossings": r.crossings,
        "divergence": r.divergence,
        "unstable_at_start": r.unstable_at_start,
        "aero_free": r.aero_free,
        "warnings": r.warnings,
        "solve_time_s": r.solve_time_s,
        "tables": r.branches.iter().map(|b| json!({
            "mode": b.mode,
            "vacuum_frequency_hz": b.vacuum_frequency_hz,
            "velocity_m_s": b.points.iter().map(|p| p.velocity_m_s).collect::<Vec<_>>(),
            "damping_g": b.points.iter().map(|p| p.damping_g).collect::<Vec<_>>(),
            "frequency_hz": b.points.iter().map(|p| p.frequency_hz).collect::<Vec<_>>(),
            "reduced_frequency": b.points.iter().map(|p| p.reduced_frequency).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}

/// Largest relative spread of the flutter speeds between methods, per Mach number.
fn agreement(results: &[MethodResult]) -> Vec<Value> {
    let mut machs: Vec<f64> = results.iter().map(|r| r.mach).collect();
    machs.dedup();
    machs
        .iter()
        .map(|&m| {
            let v: Vec<(Method, f64)> = results
                .iter()
                .filter(|r| r.mach == m)
                .filter_map(|r| r.flutter.as_ref().map(|f| (r.method, f.velocity_m_s)))
                .collect();
            let lo = v.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
            let hi = v.iter().map(|x| x.1).fold(0.0, f64::max);
            json!({
                "mach": m,
                "speeds_m_s": v.iter().map(|(me, s)| json!({"method": me.name(), "speed_m_s": s})).collect::<Vec<_>>(),
                "max_relative_spread": if v.len() > 1 { Some(hi / lo - 1.0) } else { None },
            })
        })
        .collect()
}

/// Methods that differ by more than this in flutter speed ...
const SPEED_SPREAD: f64 = 0.01;
/// ... or this in frequency are said to disagree.
const FREQUENCY_SPREAD: f64 = 0.02;

/// Warnings where the methods at one Mach number disagree beyond SPEED_SPREAD / FREQUENCY_SPREAD, or one
/// finds no flutter where another does.
fn cross_check(results: &[MethodResult]) -> Vec<String> {
    let mut machs: Vec<f64> = results.iter().map(|r| r.mach).collect();
    machs.dedup();
    let mut out = Vec::new();
    for m in machs {
        let at: Vec<&MethodResult> = results.iter().filter(|r| r.mach == m).collect();
        let found: Vec<(&str, f64, f64)> = at
            .iter()
            .filter_map(|r| {
                r.flutter
                    .as_ref()
                    .map(|f| (r.method.name(), f.velocity_m_s, f.frequency_hz))
            })
            .collect();
        let listing = found
            .iter()
            .map(|(n, v, f)| format!("{n} {v:.2} m/s at {f:.2} Hz"))
            .collect::<Vec<_>>()
            .join(", ");
        let spread = |x: Vec<f64>| {
            let lo = x.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = x.iter().cloned().fold(0.0, f64::max);
            if x.len() > 1 && lo > 0.0 {
                hi / lo - 1.0
            } else {
                0.0
            }
        };
        let sv = spread(found.iter().map(|x| x.1).collect());
        let sf = spread(found.iter().map(|x| x.2).collect());
        if sv > SPEED_SPREAD || sf > FREQUENCY_SPREAD {
            out.push(format!(
                "M {m}: the flutter methods disagree by {:.2} % in speed and {:.2} % in frequency (more than {} % / {} %): {listing}",
                100.0 * sv,
                100.0 * sf,
                100.0 * SPEED_SPREAD,
                100.0 * FREQUENCY_SPREAD
            ));
        }
        if !found.is_empty() {
            for r in at.iter().filter(|r| r.flutter.is_none()) {
                out.push(format!(
                    "M {m}: {} finds no flutter in [{}, {}] m/s, while {listing}",
                    r.method.name(),
                    r.velocity_range_m_s[0],
                    r.velocity_range_m_s[1]
                ));
            }
        }
    }
    out
}

fn write_table(path: &std::path::Path, r: &MethodResult) -> Result<()> {
    let header: Vec<String> = [
        "mode",
        "velocity_m_s",
        "damping_g",
        "frequency_hz",
        "reduced_frequency",
        "real_part_1_s",
        "density_kg_m3",
        "converged",
        "k_in_list",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let rows = r.branches.iter().flat_map(|b| {
        b.points.iter().map(move |p| {
            vec![
                Cell::from(b.mode),
                p.velocity_m_s.into(),
                p.damping_g.into(),
                p.frequency_hz.into(),
                p.reduced_frequency.into(),
                p.real_part_1_s.into(),
                p.density_kg_m3.into(),
                Cell::from(if p.converged { "true" } else { "false" }),
                Cell::from(if p.k_in_list { "true" } else { "false" }),
            ]
        })
    });
    write_csv_cells(path, &header, rows)
}

pub(super) fn write_diagram(path: &std::path::Path, r: &MethodResult, case: &str) -> Result<()> {
    let [v0, v1] = r.velocity_range_m_s;
    let in_range = |p: &dwt::flutter::VgPoint| p.velocity_m_s >= v0 && p.velocity_m_s <= v1;
    // Each branch is drawn in its own order of computation: the k method walks down the k list,
    // and V(k) may turn back, so its points (stored by V) are put back in falling k; p-k and state
    // space step V. A point left out (outside the V range, |g| > 1, a real root) breaks the line.
    let ordered = |b: &dwt::flutter::Branch| {
        let mut pts = b.points.clone();
        if r.method == Method::K {
            pts.sort_by(|p, q| q.reduced_frequency.total_cmp(&p.reduced_frequency));
        }
        pts
    };
    let nan = (f64::NAN, f64::NAN);
    let g: Vec<Series> = r
        .branches
        .iter()
        .map(|b| Series {
            name: format!("mode {} ({:.2} Hz in vacuo)", b.mode, b.vacuum_frequency_hz),
            points: ordered(b)
                .iter()
                .map(|p| match p.damping_g {
                    // |g| <= 1 keeps the crossing readable; diverging and real roots leave the panel
                    Some(g) if in_range(p) && g.abs() <= 1.0 => (p.velocity_m_s, g),
                    _ => nan,
                })
                .collect(),
            markers: false,
            colour: Some(b.mode - 1),
        })
        .collect();
    let f: Vec<Series> = r
        .branches
        .iter()
        .map(|b| Series {
            name: format!("mode {} ({:.2} Hz in vacuo)", b.mode, b.vacuum_frequency_hz),
            points: ordered(b)
                .iter()
                .map(|p| {
                    if in_range(p) {
                        (p.velocity_m_s, p.frequency_hz)
                    } else {
                        nan
                    }
                })
                .collect(),
            markers: false,
            colour: Some(b.mode - 1),
        })
        .collect();
    let title = format!("{case}: V-g / V-f, {}", r.summary());
    let g_label = if r.method == Method::K {
        "required structural damping g [-] (|g| ≤ 1)"
    } else {
        "damping g = 2 Re s / Im s [-] (|g| ≤ 1)"
    };
    let mut top = Panel::new(&title, "V [m/s]", g_label, &g);
    let mut bottom = Panel::new("", "V [m/s]", "frequency [Hz]", &f);
    top.x_range = Some((v0, v1));
    top.h_lines.push(RefLine {
        value: 0.0,
        label: String::new(),
    });
    if let Some(fl) = &r.flutter {
        let line = RefLine {
            value: fl.velocity_m_s,
            label: format!(" V_F {:.1} m/s", fl.velocity_m_s),
        };
        top.v_lines.push(line.clone());
        bottom.v_lines.push(RefLine {
            label: format!(" {:.2} Hz", fl.frequency_hz),
            ..line
        });
    }
    panels(path, 1150, &[480, 440], &[top, bottom]).map_err(|e| anyhow::anyhow!("plot {}: {e}", path.display()))
}

fn print_text(case: &str, run: &dwt::pipeline::FlutterRun, dir: &std::path::Path, files: &[String]) {
    let rep = &run.report;
    println!(
        "{case}: {} modes ({}), GAFs {} (b = {} m); modes {:.2} s, aero {:.2} s, flutter {:.2} s",
        rep.n_modes,
        rep.vacuum_frequencies_hz
            .iter()
            .map(|f| format!("{f:.2}"))
            .collect::<Vec<_>>()
            .join(", "),
        rep.gaf_method,
        rep.b_ref_m,
        run.timing_s[0],
        run.timing_s[1],
        run.timing_s[2]
    );
    for r in &rep.results {
        println!("{}", r.summary());
        if let Some(f) = &r.flutter {
            println!(
                "    density {:.4} kg/m³{}; {}",
                f.density_kg_m3,
                f.altitude_m.map(|h| format!(" (ISA {h:.0} m)")).unwrap_or_default(),
                mechanism(f, &rep.vacuum_frequencies_hz)["text"].as_str().unwrap_or("")
            );
        }
        for e in &r.aero_free {
            println!("    {}", dwt::flutter::aero_free::describe(e));
        }
        match &r.divergence {
            None => println!("    static divergence: none"),
            Some(d) => match d.velocity_m_s {
                Some(v) => println!(
                    "    static divergence at {v:.1} m/s (q∞ {:.0} Pa)",
                    d.dynamic_pressure_pa
                ),
                None => println!(
                    "    static divergence at q∞ {:.0} Pa (beyond the atmosphere)",
                    d.dynamic_pressure_pa
                ),
            },
        }
    }
    println!("files in {}: {}", dir.display(), files.join(", "));
}

/// One row per (Mach, method): the onset table, and with several Mach numbers the flutter speed
/// over Mach (the paper's Fig. 7 axis).
fn write_summary(dir: &std::path::Path, results: &[MethodResult], plots: bool, case: &str) -> Result<Vec<String>> {
    let methods = [Method::Pk, Method::K, Method::StateSpace];
    let header: Vec<String> = [
        "mach",
        "method",
        "flutter_speed_m_s",
        "flutter_frequency_hz",
        "reduced_frequency",
        "density_kg_m3",
        "flutter_branch_mode",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let rows = results.iter().map(|r| {
        let f = r.flutter.as_ref();
        vec![
            Cell::from(r.mach),
            Cell::from(r.method.name()),
            f.map(|f| f.velocity_m_s).into(),
            f.map(|f| f.frequency_hz).into(),
            f.map(|f| f.reduced_frequency).into(),
            f.map(|f| f.density_kg_m3).into(),
            f.map_or(Cell::None, |f| Cell::from(f.mode)),
        ]
    });
    write_csv_cells(&dir.join("flutter_summary.csv"), &header, rows)?;
    let mut files = vec!["flutter_summary.csv".to_string()];
    let mut machs: Vec<f64> = results.iter().map(|r| r.mach).collect();
    machs.dedup();
    if plots && machs.len() > 1 {
        let series: Vec<Series> = methods
            .iter()
            .enumerate()
            .map(|(i, m)| Series {
                name: m.name().to_string(),
                points: results
                    .iter()
                    .filter(|r| r.method == *m)
                    .filter_map(|r| r.flutter.as_ref().map(|f| (r.mach, f.velocity_m_s)))
                    .collect(),
                markers: false,
                colour: Some(i),
            })
            .filter(|s| !s.points.is_empty())
            .collect();
        // Markers at the Mach numbers solved; the lines only join them.
        let mut series = series;
        let marks: Vec<Series> = series
            .iter()
            .map(|s| Series {
                name: String::new(),
                points: s.points.clone(),
                markers: true,
                colour: s.colour,
            })
            .collect();
        series.extend(marks);
        let name = "flutter_vs_mach.png";
        super::plot::lines(
            &dir.join(name),
            &format!("{case}: flutter speed over Mach"),
            "Mach number",
            "flutter speed V_F [m/s]",
            &series,
            false,
            false,
        )
        .map_err(|e| anyhow::anyhow!("plot {name}: {e}"))?;
        files.push(name.to_string());
    }
    Ok(files)
}
