//! Case files: TOML read with serde, one struct per section, unknown keys rejected, `--set`
//! overrides, and errors that name the file, line, key and value on one line.

pub mod aero_section;
pub mod builtin;
pub mod control;
pub mod error;
pub mod flutter_section;
pub mod locate;
pub mod loop_section;
pub mod overrides;
pub mod ranges;
pub mod sections;
pub mod sizes;

pub use error::CaseError;
pub use sections::*;

use std::path::{Path, PathBuf};

/// Where a case came from: relative paths in it are resolved against `base_dir`.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseSource {
    Builtin(&'static str),
    File(PathBuf),
}

/// A parsed, overridden and checked case, with the text it was read from.
#[derive(Debug, Clone)]
pub struct LoadedCase {
    pub case: Case,
    pub source: CaseSource,
    /// The case text after `--set` overrides (what `case` was read from).
    pub effective_text: String,
    /// Values outside the ranges real hardware has (`ranges`), one line each.
    pub warnings: Vec<String>,
    original_text: String,
    overridden: Vec<(String, String)>,
}

impl LoadedCase {
    /// Name used in messages: the file path or `builtin:NAME`.
    pub fn origin(&self) -> String {
        match &self.source {
            CaseSource::Builtin(n) => format!("builtin:{n}"),
            CaseSource::File(p) => p.display().to_string(),
        }
    }

    pub fn base_dir(&self) -> Option<&Path> {
        match &self.source {
            CaseSource::Builtin(_) => None,
            CaseSource::File(p) => p.parent(),
        }
    }

    /// Record that a command-line flag (e.g. `--n-modes 5`) sets `key`, so errors at that key
    /// blame the flag rather than a line of the file.
    pub fn set_by_flag(&mut self, key: &str, flag: impl Into<String>) {
        self.overridden.push((key.to_string(), flag.into()));
    }

    /// Whether a command-line flag set `key` (or a table above it).
    pub fn is_overridden(&self, key: &str) -> bool {
        self.overridden
            .iter()
            .any(|(p, _)| key == p || key.starts_with(&format!("{p}.")))
    }

    /// An error about the value at `key`, pointing at its line (or at the `--set` that made it).
    pub fn invalid(&self, key: &str, value: impl ToString, reason: impl Into<String>) -> CaseError {
        if let Some((_, arg)) = self
            .overridden
            .iter()
            .rev()
            .find(|(p, _)| key == p || key.starts_with(&format!("{p}.")))
        {
            return CaseError::Override {
                arg: arg.clone(),
                message: format!("{key} = {}: {}", value.to_string(), reason.into()),
            };
        }
        CaseError::Invalid {
            origin: self.origin(),
            line: locate::line_of(&self.original_text, key),
            key: key.to_string(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

/// Load a case by path or built-in name, apply `--set` overrides and check every value.
pub fn load(spec: &str, sets: &[String]) -> Result<LoadedCase, CaseError> {
    let path = Path::new(spec);
    let (source, text) = if let Ok(meta) = std::fs::metadata(path) {
        let what = if meta.is_dir() {
            Some("a directory")
        } else if !meta.is_file() {
            Some("a device or other special file")
        } else {
            None
        };
        if let Some(what) = what {
            return Err(CaseError::NotACaseFile {
                path: spec.to_string(),
                what,
                available: builtin::case_names(),
            });
        }
        let text = std::fs::read_to_string(path).map_err(|error| CaseError::Io {
            path: spec.to_string(),
            error,
        })?;
        (CaseSource::File(path.to_path_buf()), text)
    } else if let Some(b) = builtin::case(spec) {
        (CaseSource::Builtin(b.name), b.text.to_string())
    } else if spec.ends_with(".toml") || spec.contains('/') {
        // metadata failed: say why (missing, permission, ...) once
        let error = std::fs::metadata(path)
            .err()
            .unwrap_or_else(|| std::io::Error::from(std::io::ErrorKind::NotFound));
        return Err(CaseError::Io {
            path: spec.to_string(),
            error,
        });
    } else {
        return Err(CaseError::UnknownCase {
            name: spec.to_string(),
            available: builtin::case_names(),
        });
    };
    load_text(source, text, sets)
}

/// Parse case text from a known source.
pub fn load_text(source: CaseSource, text: String, sets: &[String]) -> Result<LoadedCase, CaseError> {
    let origin = match &source {
        CaseSource::Builtin(n) => format!("builtin:{n}"),
        CaseSource::File(p) => p.display().to_string(),
    };
    // Read the file as written first, so syntax and unknown-key errors point at its own lines.
    let _: Case = toml::from_str(&text).map_err(|e| error::from_toml(&origin, &text, &e))?;
    let mut doc: toml_edit::DocumentMut = text.parse().map_err(|e: toml_edit::TomlError| CaseError::Syntax {
        origin: origin.clone(),
        line: 0,
        column: 0,
        snippet: String::new(),
        message: e.message().to_string(),
    })?;
    let mut overridden = Vec::new();
    let mut made = Vec::new();
    let defaults = overrides::default_sections();
    for arg in sets {
        let applied = overrides::apply_with_defaults(&mut doc, arg, &defaults)?;
        if let Some(section) = applied.made_section {
            made.push((section, arg.clone()));
        }
        overridden.push((applied.path, format!("--set {arg}")));
    }
    let effective_text = doc.to_string();
    let case: Case = toml::from_str(&effective_text).map_err(|e| {
        let mut msg = e.message().lines().next().unwrap_or("invalid value").to_string();
        // A section made by --set holds only its keys: say so, rather than a bare "missing field".
        let mut arg = format!("--set {}", sets.join(" --set "));
        if let Some((section, a)) = made.first() {
            msg = format!(
                "{msg}: the case has no [{section}] section, and --set can add keys to a section but not make one \
                 that has required fields; add [{section}] to the case file"
            );
            arg = format!("--set {a}");
        }
        CaseError::Override { arg, message: msg }
    })?;
    let mut loaded = LoadedCase {
        case,
        source,
        effective_text,
        warnings: Vec::new(),
        original_text: text,
        overridden,
    };
    validate(&loaded)?;
    loaded.warnings = ranges::warnings(&loaded);
    Ok(loaded)
}

fn finite_positive(lc: &LoadedCase, key: &str, v: f64) -> Result<(), CaseError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(lc.invalid(key, num(v), "must be finite and > 0"))
    }
}

/// A number as a message shows it: as written when short, else in exponent form (1e-300, not
/// three hundred zeros).
pub fn num(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e7).contains(&a) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

pub use crate::rig::discrete::whole_steps as is_whole_multiple;

/// Checks that need no other stage's data (node ids are checked against the modal model later).
fn validate(lc: &LoadedCase) -> Result<(), CaseError> {
    let c = &lc.case;
    if c.case.name.trim().is_empty() {
        return Err(lc.invalid("case.name", "\"\"", "must not be empty"));
    }
    match (&c.structure.modal_model, &c.fe) {
        (Some(m), None) if m.trim().is_empty() => {
            return Err(lc.invalid("structure.modal_model", "\"\"", "name a built-in modal model or a file"));
        }
        (Some(m), Some(_)) => {
            return Err(lc.invalid(
                "structure.modal_model",
                format!("\"{m}\""),
                "give either structure.modal_model or an [fe] section, not both",
            ));
        }
        (None, None) => {
            return Err(lc.invalid(
                "structure",
                "no modal_model",
                "give structure.modal_model (a built-in name or a .json file) or an [fe] section",
            ));
        }
        _ => {}
    }
    if let Some(n) = c.structure.n_modes {
        if n == 0 {
            return Err(lc.invalid("structure.n_modes", n, "must be >= 1"));
        }
    }
    if let Some(z) = c.structure.damping_ratio {
        if !(z.is_finite() && (0.0..1.0).contains(&z)) {
            return Err(lc.invalid("structure.damping_ratio", z, "must be in [0, 1)"));
        }
    }
    let d = c.exciter_defaults.params();
    for p in crate::exciters::ExciterParam::ALL {
        if let Err(msg) = p.check(p.get(&d)) {
            return Err(lc.invalid(&format!("exciter_defaults.{}", p.field_name()), p.get(&d), rule(&msg)));
        }
    }
    // No exciter is fine for the stages that do not build the rig (modes, aero, flutter);
    // `pipeline::rig_design` says "add at least one [[exciters]] entry" when it needs them.
    for (i, e) in c.exciters.iter().enumerate() {
        for p in crate::exciters::ExciterParam::ALL {
            if let Some(v) = e.override_for(p) {
                if let Err(msg) = p.check(v) {
                    return Err(lc.invalid(&format!("exciters[{}].{}", i + 1, p.field_name()), v, rule(&msg)));
                }
            }
        }
    }
    finite_positive(lc, "rig.internal_step_s", c.rig.internal_step_s)?;
    if let Err((key, value, reason)) = c.dwt_loop.check() {
        return Err(lc.invalid(key, value, reason));
    }
    let demo = &c.demo;
    if !c.exciters.is_empty() && (demo.drive_exciter == 0 || demo.drive_exciter > c.exciters.len()) {
        return Err(lc.invalid(
            "demo.drive_exciter",
            demo.drive_exciter,
            format!("must be in 1..={} (the number of exciters)", c.exciters.len()),
        ));
    }
    if !demo.amplitude_v.is_finite() {
        return Err(lc.invalid("demo.amplitude_v", demo.amplitude_v, "must be finite"));
    }
    finite_positive(lc, "demo.sweep_start_hz", demo.sweep_start_hz)?;
    finite_positive(lc, "demo.sweep_duration_s", demo.sweep_duration_s)?;
    finite_positive(lc, "demo.communication_step_s", demo.communication_step_s)?;
    if !(demo.tail_s.is_finite() && demo.tail_s >= 0.0) {
        return Err(lc.invalid("demo.tail_s", demo.tail_s, "must be finite and >= 0"));
    }
    if !(demo.sweep_end_hz.is_finite() && demo.sweep_end_hz > demo.sweep_start_hz) {
        return Err(lc.invalid(
            "demo.sweep_end_hz",
            demo.sweep_end_hz,
            format!("must be above demo.sweep_start_hz = {}", demo.sweep_start_hz),
        ));
    }
    if demo.sweep_end_hz >= 0.5 / demo.communication_step_s {
        return Err(lc.invalid(
            "demo.sweep_end_hz",
            demo.sweep_end_hz,
            format!(
                "must be below the Nyquist frequency {} Hz of the communication step",
                0.5 / demo.communication_step_s
            ),
        ));
    }
    if is_whole_multiple(demo.communication_step_s, c.rig.internal_step_s).is_none() {
        return Err(lc.invalid(
            "demo.communication_step_s",
            demo.communication_step_s,
            format!(
                "must be a whole multiple of rig.internal_step_s = {}",
                c.rig.internal_step_s
            ),
        ));
    }
    if let Some(a) = &c.aero {
        a.validate().map_err(|e| aero_section::case_error(lc, e))?;
    }
    if c.flutter.is_some() {
        flutter_section::validate(lc)?;
    }
    control::validate(lc)?;
    sizes::check(lc)
}

/// "resistance_ohm = -0.5 must be > 0" → "must be > 0" (the key and value are printed already).
fn rule(msg: &str) -> String {
    msg.find("must")
        .map(|i| msg[i..].to_string())
        .unwrap_or_else(|| msg.to_string())
}

#[cfg(test)]
mod tests;
