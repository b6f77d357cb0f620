//! Where results go: one JSON object on stdout with --json, a text report otherwise, and
//! CSV/PNG files in the output directory. Progress and logs go to stderr: a bar when stderr is a
//! terminal, one line per stage otherwise, nothing with --quiet.

use anyhow::{Context, Result};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// `-o DIR` as given, else `dwt-out/<case>/<command>`: each command its own folder, so that one
/// command's files (a controller's figures) never replace another's (the demo's report figures).
pub fn out_dir(explicit: &Option<PathBuf>, case_name: &str, command: &str) -> Result<PathBuf> {
    let dir = explicit
        .clone()
        .unwrap_or_else(|| PathBuf::from("dwt-out").join(case_name).join(command));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating output directory {}", dir.display()))?;
    Ok(dir)
}

/// One CSV cell: integers and categories keep their type, so that csv readers and pandas need no converter.
pub enum Cell {
    Int(i64),
    Float(f64),
    Text(String),
    /// A value that does not exist (no flutter in range): an empty cell, read as missing.
    None,
}

impl From<f64> for Cell {
    fn from(v: f64) -> Self {
        Cell::Float(v)
    }
}
impl From<Option<f64>> for Cell {
    fn from(v: Option<f64>) -> Self {
        v.map_or(Cell::None, Cell::Float)
    }
}
impl From<usize> for Cell {
    fn from(v: usize) -> Self {
        Cell::Int(v as i64)
    }
}
impl From<u32> for Cell {
    fn from(v: u32) -> Self {
        Cell::Int(v.into())
    }
}
impl From<&str> for Cell {
    fn from(v: &str) -> Self {
        Cell::Text(v.to_string())
    }
}

impl Cell {
    fn text(&self) -> String {
        match self {
            Cell::Int(v) => v.to_string(),
            // a non-finite number is not a value a reader can use: missing, as None
            Cell::Float(v) if v.is_finite() => format!("{v:.9e}"),
            Cell::Float(_) | Cell::None => String::new(),
            // names are plain words; quote one that holds a separator
            Cell::Text(s) if s.contains([',', '"', '\n']) => format!("\"{}\"", s.replace('"', "\"\"")),
            Cell::Text(s) => s.clone(),
        }
    }
}

/// Write a CSV file of floats from a header and rows of numbers.
pub fn write_csv(path: &Path, header: &[String], rows: impl Iterator<Item = Vec<f64>>) -> Result<()> {
    write_csv_cells(path, header, rows.map(|r| r.into_iter().map(Cell::Float).collect()))
}

/// Write a CSV file from a header and rows of typed cells.
pub fn write_csv_cells(path: &Path, header: &[String], rows: impl Iterator<Item = Vec<Cell>>) -> Result<()> {
    let mut s = header.join(",");
    s.push('\n');
    for r in rows {
        let line: Vec<String> = r.iter().map(Cell::text).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    std::fs::write(path, s).with_context(|| format!("writing {}", path.display()))
}

pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    std::fs::write(path, serde_json::to_string_pretty(value)? + "\n")
        .with_context(|| format!("writing {}", path.display()))
}

pub fn print_json(value: &serde_json::Value) {
    println!("{}", serde_json::to_string(value).expect("JSON values serialise"));
}

static QUIET: AtomicBool = AtomicBool::new(false);

/// `--quiet`: no progress on stderr (warnings and errors still print).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// How progress shows: a bar on a terminal, a line per stage in a log, nothing with --quiet.
fn progress_hidden(line: impl FnOnce() -> String) -> bool {
    if quiet() {
        return true;
    }
    if std::io::stderr().is_terminal() {
        return false;
    }
    eprintln!("dwt: {}", line());
    true
}

pub fn progress_bar(total: u64, what: &str) -> indicatif::ProgressBar {
    if progress_hidden(|| format!("{what} ({total} steps)")) {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(total);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{msg:>12} [{bar:40}] {percent:>3}% {eta}")
            .expect("static template")
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}

/// A spinner for a stage of unknown length.
pub fn spinner(what: &str) -> indicatif::ProgressBar {
    if progress_hidden(|| what.to_string()) {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new_spinner();
    pb.set_style(indicatif::ProgressStyle::with_template("{spinner} {msg} {elapsed}").expect("static template"));
    pb.set_message(what.to_string());
    pb.enable_steady_tick(std::time::Duration::from_millis(120));
    pb
}
