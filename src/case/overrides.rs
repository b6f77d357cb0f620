//! `--set section.key=value`: change any value of a case before it is read.
//! Array entries are addressed 1-based, as `exciters[2].resistance_ohm` or `exciters.2.resistance_ohm`.

use super::error::CaseError;
use super::locate::{parse_path, Seg};
use toml_edit::{DocumentMut, Item, Table, Value};

const FROM_ONE: &str = "array entries are numbered from 1: the first is [1] or .1";

/// Parse one `--set` argument into its canonical path and value.
pub fn parse_arg(arg: &str) -> Result<(Vec<Seg>, Value), CaseError> {
    let err = |message: String| CaseError::Override {
        arg: format!("--set {arg}"),
        message,
    };
    let (path, raw) = arg
        .split_once('=')
        .ok_or_else(|| err("expected section.key=value".into()))?;
    let path = path.trim();
    if path.is_empty() {
        return Err(err("the key is empty".into()));
    }
    // brackets are 1-based like dotted indices: [0] or [x] would otherwise read as entry 1 or vanish
    for inner in path.split('[').skip(1) {
        let k = inner.split(']').next().unwrap_or_default();
        match k.parse::<usize>() {
            Ok(0) => return Err(err(format!("{FROM_ONE} ('[0]' in '{path}')"))),
            Ok(_) => {}
            Err(_) => return Err(err(format!("bad index '[{k}]': {FROM_ONE}"))),
        }
    }
    // "exciters.2.node" → "exciters[2].node"
    let mut segs = Vec::new();
    for s in parse_path(path) {
        match s {
            Seg::Key(k) if !k.is_empty() && k.chars().all(|c| c.is_ascii_digit()) => {
                let i: usize = k.parse().map_err(|_| err(format!("bad index '{k}'")))?;
                if i == 0 {
                    return Err(err(format!("{FROM_ONE} ('.0' in '{path}')")));
                }
                segs.push(Seg::Index(i - 1));
            }
            Seg::Key(k) if k.is_empty() => return Err(err(format!("empty key segment in '{path}'"))),
            other => segs.push(other),
        }
    }
    if !matches!(segs.last(), Some(Seg::Key(_))) {
        return Err(err("the path must end in a key".into()));
    }
    let raw = raw.trim();
    // A TOML literal if it is one (numbers, booleans, quoted strings, arrays), else a bare string.
    let value = raw.parse::<Value>().unwrap_or_else(|_| Value::from(raw));
    Ok((segs, value))
}

/// Canonical text of a path: `exciters[2].resistance_ohm`.
pub fn path_text(segs: &[Seg]) -> String {
    let mut s = String::new();
    for seg in segs {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{}]", i + 1)),
        }
    }
    s
}

/// What one `--set` did: the canonical path it changed, and the first section it had to make
/// from nothing (no default exists for it, so the section holds only this key).
#[derive(Debug, Clone, PartialEq)]
pub struct Applied {
    pub path: String,
    pub made_section: Option<String>,
}

/// The sections that have defaults (`[rig]`, `[demo]`, `[exciter_defaults]`, `[control]`,
/// `[study.tracking]`, `[study.sensitivity]`) as TOML: a `--set` into one the case lacks starts
/// from these, so `control.w_p.band_hz` alone gives a whole W_P rather than one without `kind`.
pub fn default_sections() -> DocumentMut {
    use super::control::{ControlSection, SensitivitySection, TrackingSection};
    #[derive(serde::Serialize)]
    struct Study {
        tracking: TrackingSection,
        sensitivity: SensitivitySection,
    }
    #[derive(serde::Serialize)]
    struct Defaults {
        exciter_defaults: super::ExciterDefaults,
        rig: super::RigSection,
        demo: super::DemoSection,
        #[serde(rename = "loop")]
        dwt_loop: super::loop_section::LoopSection,
        control: ControlSection,
        study: Study,
    }
    let d = Defaults {
        exciter_defaults: Default::default(),
        rig: Default::default(),
        demo: Default::default(),
        dwt_loop: Default::default(),
        control: Default::default(),
        study: Study {
            tracking: Default::default(),
            sensitivity: Default::default(),
        },
    };
    toml::to_string(&d)
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or_default()
}

/// The table at `keys` of the defaults, if there is one.
fn default_table(defaults: &DocumentMut, keys: &[&str]) -> Option<Table> {
    let mut t = defaults.as_table();
    for k in keys {
        t = t.get(k)?.as_table()?;
    }
    Some(t.clone())
}

/// Apply one `--set` to the document; returns the canonical path it changed.
pub fn apply(doc: &mut DocumentMut, arg: &str) -> Result<String, CaseError> {
    Ok(apply_with_defaults(doc, arg, &DocumentMut::new())?.path)
}

/// `apply`, filling a missing section from `defaults` (see `default_sections`) before setting.
pub fn apply_with_defaults(doc: &mut DocumentMut, arg: &str, defaults: &DocumentMut) -> Result<Applied, CaseError> {
    let (segs, value) = parse_arg(arg)?;
    let err = |message: String| CaseError::Override {
        arg: format!("--set {arg}"),
        message,
    };
    let mut table: &mut Table = doc.as_table_mut();
    let mut made_section = None;
    // Key path of `table` when every step so far was a plain key (defaults have no arrays).
    let mut keys: Option<Vec<&str>> = Some(Vec::new());
    let mut i = 0;
    while i + 1 < segs.len() {
        let Seg::Key(k) = &segs[i] else {
            return Err(err("an index must follow an array name".into()));
        };
        if let Some(Seg::Index(idx)) = segs.get(i + 1) {
            let item = table.get_mut(k).ok_or_else(|| err(format!("the case has no '{k}'")))?;
            let arr = item
                .as_array_of_tables_mut()
                .ok_or_else(|| err(format!("'{k}' is not a list of tables")))?;
            let len = arr.len();
            table = arr
                .get_mut(*idx)
                .ok_or_else(|| err(format!("'{k}' has {len} entries, there is no entry {}", idx + 1)))?;
            i += 2;
            keys = None;
        } else {
            if let Some(ks) = keys.as_mut() {
                ks.push(k.as_str());
            }
            if !table.contains_key(k) {
                let filled = keys.as_deref().and_then(|ks| default_table(defaults, ks));
                let t = filled.unwrap_or_else(|| {
                    made_section.get_or_insert_with(|| path_text(&segs[..=i]));
                    let mut t = Table::new();
                    t.set_implicit(true);
                    t
                });
                table.insert(k, Item::Table(t));
            }
            let entry = table.entry(k).or_insert(Item::None);
            table = entry
                .as_table_mut()
                .ok_or_else(|| err(format!("'{k}' is a value, not a section")))?;
            i += 1;
        }
    }
    let Some(Seg::Key(last)) = segs.last() else {
        return Err(err("the path must end in a key".into()));
    };
    table.insert(last, Item::Value(value));
    Ok(Applied {
        path: path_text(&segs),
        made_section,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_nested_and_array_values() {
        let mut doc: DocumentMut = "[rig]\ninternal_step_s = 1e-4\n[[exciters]]\nnode = 1\n[[exciters]]\nnode = 2\n"
            .parse()
            .unwrap();
        assert_eq!(
            apply(&mut doc, "rig.internal_step_s=2e-4").unwrap(),
            "rig.internal_step_s"
        );
        assert_eq!(
            apply(&mut doc, "exciters.2.resistance_ohm=0.6").unwrap(),
            "exciters[2].resistance_ohm"
        );
        assert_eq!(apply(&mut doc, "case.name=hello").unwrap(), "case.name");
        let t = doc.to_string();
        assert!(t.contains("internal_step_s = 2e-4"), "{t}");
        assert!(t.contains("resistance_ohm = 0.6"), "{t}");
        assert!(t.contains("name = \"hello\""), "{t}");
    }

    #[test]
    fn a_missing_section_starts_from_its_defaults() {
        let defaults = default_sections();
        let mut doc: DocumentMut = "[case]\nname = \"x\"\n".parse().unwrap();
        let a = apply_with_defaults(&mut doc, "control.w_p.band_hz=[4, 18]", &defaults).unwrap();
        assert_eq!(a.made_section, None);
        // the rest of W_P is the paper's (its kind and order), the band is the override
        let text = doc.to_string();
        let c: super::super::control::ControlSection = toml::from_str(
            &text[text.find("[control]").unwrap()..]
                .replacen("[control]", "", 1)
                .replace("[control.", "["),
        )
        .unwrap();
        let paper = crate::control::weights::WeightSpec::paper_performance();
        assert_eq!(c.w_p.kind, paper.kind);
        assert_eq!(c.w_p.order, paper.order);
        assert_eq!(c.w_p.band_hz, Some([4.0, 18.0]));
        // a section without defaults is made with the one key, and said so
        let a = apply_with_defaults(&mut doc, "flutter.n_velocities=10", &defaults).unwrap();
        assert_eq!(a.made_section.as_deref(), Some("flutter"));
    }

    #[test]
    fn errors_name_the_argument() {
        let mut doc: DocumentMut = "[[exciters]]\nnode = 1\n".parse().unwrap();
        let e = apply(&mut doc, "exciters[3].node=4").unwrap_err().to_string();
        assert!(e.contains("exciters[3].node=4") && e.contains("1 entries"), "{e}");
        assert!(apply(&mut doc, "novalue").is_err());
    }

    #[test]
    fn indices_are_one_based_in_both_spellings() {
        let mut doc: DocumentMut = "[[exciters]]\nnode = 1\n[[exciters]]\nnode = 2\n".parse().unwrap();
        apply(&mut doc, "exciters[2].node=7").unwrap();
        apply(&mut doc, "exciters.1.node=5").unwrap();
        let t = doc.to_string();
        assert!(t.contains("node = 5") && t.contains("node = 7"), "{t}");
        // [0] used to read as entry 1, silently; a non-number vanished from the path
        for bad in [
            "exciters[0].node=3",
            "exciters.0.node=3",
            "exciters[x].node=3",
            "exciters[].node=3",
        ] {
            let e = apply(&mut doc, bad).unwrap_err().to_string();
            assert!(e.contains(bad) && e.contains("numbered from 1"), "{e}");
        }
        assert_eq!(doc.to_string(), t, "a refused --set changes nothing");
    }
}
