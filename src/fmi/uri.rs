//! fmuResourceLocation → a directory. Importers send `file:/p`, `file:///p`, `file:////p`
//! (and `file://localhost/p`), sometimes percent-escaped, sometimes a bare path.

use std::path::PathBuf;

pub fn resource_dir(uri: &str) -> Result<PathBuf, String> {
    let uri = uri.trim();
    if uri.is_empty() {
        return Err("fmuResourceLocation is empty".into());
    }
    let path = if let Some(rest) = strip_scheme(uri) {
        let rest = rest.strip_prefix("//localhost").unwrap_or(rest);
        // Collapse any run of leading slashes to one: file:/, file:///, file://// all mean /.
        let trimmed = rest.trim_start_matches('/');
        format!("/{trimmed}")
    } else if uri.contains("://") {
        return Err(format!("fmuResourceLocation '{uri}' is not a file: URI"));
    } else {
        uri.to_string()
    };
    Ok(PathBuf::from(percent_decode(&path)?))
}

fn strip_scheme(uri: &str) -> Option<&str> {
    if uri.len() >= 5 && uri[..5].eq_ignore_ascii_case("file:") {
        Some(&uri[5..])
    } else {
        None
    }
}

fn percent_decode(s: &str) -> Result<String, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = s
                .get(i + 1..i + 3)
                .ok_or_else(|| format!("truncated percent escape in '{s}'"))?;
            let v = u8::from_str_radix(hex, 16).map_err(|_| format!("bad percent escape '%{hex}' in '{s}'"))?;
            out.push(v);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("resource path '{s}' is not UTF-8 after unescaping"))
}

#[cfg(test)]
mod tests {
    use super::resource_dir;
    use std::path::PathBuf;

    #[test]
    fn accepts_the_forms_importers_send() {
        for uri in [
            "file:/tmp/a b/resources",
            "file:///tmp/a%20b/resources",
            "file:////tmp/a%20b/resources",
            "file://localhost/tmp/a%20b/resources",
            "FILE:///tmp/a%20b/resources/",
            "/tmp/a b/resources",
        ] {
            let p = resource_dir(uri).unwrap();
            assert_eq!(
                p.components().collect::<Vec<_>>(),
                PathBuf::from("/tmp/a b/resources").components().collect::<Vec<_>>(),
                "{uri}"
            );
        }
    }

    #[test]
    fn rejects_other_schemes_and_bad_escapes() {
        assert!(resource_dir("http://x/resources").is_err());
        assert!(resource_dir("file:///tmp/%zz").is_err());
        assert!(resource_dir("").is_err());
    }
}
