//! `--set section.key=value`: change any value of a case before it is read.
//! Array entries are addressed 1-based, as `exciters[2].resistance_ohm` or `exciters.2.resistance_ohm`.

use super::error::CaseError;
use super::locate::{parse_path, Seg};
use toml_edit::{DocumentMut, Item, Table, Value};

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
    // "exciters.2.node" → "exciters[2].node"
    let mut segs = Vec::new();
    for s in parse_path(path) {
        match s {
            Seg::Key(k) if !k.is_empty() && k.chars().all(|c| c.is_ascii_digit()) => {
                let i: usize = k.parse().map_err(|_| err(format!("bad index '{k}'")))?;
                if i == 0 {
                    return Err(err("array entries are numbered from 1".into()));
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

/// Apply one `--set` to the document; returns the canonical path it changed.
pub fn apply(doc: &mut DocumentMut, arg: &str) -> Result<String, CaseError> {
    let (segs, value) = parse_arg(arg)?;
    let err = |message: String| CaseError::Override {
        arg: format!("--set {arg}"),
        message,
    };
    let mut table: &mut Table = doc.as_table_mut();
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
        } else {
            let entry = table.entry(k).or_insert_with(|| {
                let mut t = Table::new();
                t.set_implicit(true);
                Item::Table(t)
            });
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
    Ok(path_text(&segs))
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
    fn errors_name_the_argument() {
        let mut doc: DocumentMut = "[[exciters]]\nnode = 1\n".parse().unwrap();
        let e = apply(&mut doc, "exciters[3].node=4").unwrap_err().to_string();
        assert!(e.contains("exciters[3].node=4") && e.contains("1 entries"), "{e}");
        assert!(apply(&mut doc, "novalue").is_err());
    }
}
