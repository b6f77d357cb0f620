//! fmuResourceLocation → a directory. Importers send `file:/p`, `file:///p`, `file:////p`
//! (and `file://localhost/p`), sometimes percent-escaped, sometimes a bare path.

use std::path::PathBuf;

pub fn resource_dir(uri: &str) -> Result<PathBuf, String> {
    let uri = uri.trim();
    if uri.is_empty() {
        return Err("fmuResourceLocation is empty".into());
    }
    let path = if let Some(rest) = strip_scheme(uri) {
        let rest = without_local_host(uri, rest)?;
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

/// The path after `file:` without its authority: empty (`file:///p`) or `localhost` (RFC 8089); any
/// other host is a remote file this process cannot open, refused rather than read as a local path.
fn without_local_host<'a>(uri: &str, rest: &'a str) -> Result<&'a str, String> {
    let Some(after) = rest.strip_prefix("//") else {
        return Ok(rest); // file:/p
    };
    let end = after.find('/').unwrap_or(after.len());
    let host = &after[..end];
    if host.is_empty() || host.eq_ignore_ascii_case("localhost") {
        Ok(&after[end..])
    } else {
        Err(format!(
            "fmuResourceLocation '{uri}' names the remote host '{host}': only local files can be read \
             (file:///path or file://localhost/path)"
        ))
    }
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
    fn a_remote_host_is_refused_and_the_local_host_accepted() {
        for uri in [
            "file://otherhost/p",
            "file://example.com/tmp/resources",
            "file://localhost.evil/p",
        ] {
            let e = resource_dir(uri).unwrap_err();
            assert!(e.contains("remote host") && e.contains(uri), "{uri}: {e}");
        }
        assert_eq!(
            resource_dir("file://otherhost/p")
                .unwrap_err()
                .matches("'otherhost'")
                .count(),
            1
        );
        for uri in [
            "file://localhost/p",
            "file://LOCALHOST/p",
            "file:///p",
            "file:/p",
            "file:////p",
        ] {
            assert_eq!(resource_dir(uri).unwrap(), PathBuf::from("/p"), "{uri}");
        }
        // a host with nothing after it is a remote host too, not the root directory
        assert!(resource_dir("file://otherhost").is_err());
    }

    #[test]
    fn rejects_other_schemes_and_bad_escapes() {
        assert!(resource_dir("http://x/resources").is_err());
        assert!(resource_dir("file:///tmp/%zz").is_err());
        assert!(resource_dir("").is_err());
    }
}
