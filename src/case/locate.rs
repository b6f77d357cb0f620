//! Find the line a key path sits on, so validation errors can point into the file.

use toml_edit::{ImDocument, Item, Table};

/// One step of a key path: a table key, or a 0-based index into an array (of tables).
#[derive(Debug, Clone, PartialEq)]
pub enum Seg {
    Key(String),
    Index(usize),
}

/// Parse "exciters[2].resistance_ohm" (1-based indices, as users and messages write them).
pub fn parse_path(path: &str) -> Vec<Seg> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let mut rest = part;
        if let Some(b) = rest.find('[') {
            out.push(Seg::Key(rest[..b].to_string()));
            rest = &rest[b..];
            while let Some(stripped) = rest.strip_prefix('[') {
                let end = stripped.find(']').unwrap_or(stripped.len());
                if let Ok(i) = stripped[..end].parse::<usize>() {
                    out.push(Seg::Index(i.saturating_sub(1)));
                }
                rest = stripped.get(end + 1..).unwrap_or("");
            }
        } else {
            out.push(Seg::Key(rest.to_string()));
        }
    }
    out
}

/// 1-based line of the item at `path` in `text`, or of its nearest existing parent.
pub fn line_of(text: &str, path: &str) -> Option<usize> {
    let doc: ImDocument<String> = text.parse().ok()?;
    let span = in_table(doc.as_table(), &parse_path(path))?;
    Some(super::error::line_col(text, span.start).0)
}

type Span = std::ops::Range<usize>;

fn in_table(t: &Table, segs: &[Seg]) -> Option<Span> {
    match segs.first() {
        Some(Seg::Key(k)) => match t.get_key_value(k) {
            Some((key, item)) if segs.len() == 1 => key.span().or_else(|| in_item(item, &[])),
            Some((key, item)) => in_item(item, &segs[1..]).or_else(|| key.span()),
            None => t.span(),
        },
        _ => t.span(),
    }
}

fn in_item(item: &Item, segs: &[Seg]) -> Option<Span> {
    match item {
        Item::Table(t) => in_table(t, segs),
        Item::ArrayOfTables(a) => match segs.first() {
            Some(Seg::Index(i)) => a.get(*i).and_then(|t| in_table(t, &segs[1..])),
            _ => a.span(),
        },
        Item::Value(v) => v.span(),
        Item::None => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "[case]\nname = \"x\"\n\n[rig]\ninternal_step_s = -1.0\n\n[[exciters]]\nnode = 3\n\n[[exciters]]\nnode = 4\nresistance_ohm = -0.5\n";

    #[test]
    fn finds_keys_and_array_entries() {
        assert_eq!(line_of(TEXT, "rig.internal_step_s"), Some(5));
        assert_eq!(line_of(TEXT, "exciters[2].resistance_ohm"), Some(12));
        assert_eq!(line_of(TEXT, "exciters[1].node"), Some(8));
        assert_eq!(line_of(TEXT, "case.name"), Some(2));
    }

    #[test]
    fn path_parsing_is_one_based() {
        assert_eq!(
            parse_path("exciters[2].node"),
            vec![Seg::Key("exciters".into()), Seg::Index(1), Seg::Key("node".into())]
        );
    }
}
