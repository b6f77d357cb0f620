//! Case errors: each is one line that names the file, the line, the key and the value.

#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// `error` is printed here and is not the `source()`, so a chain printer shows it once.
    #[error("cannot read case file {path}: {error}")]
    Io { path: String, error: std::io::Error },
    #[error("{path} is {what}, not a case file (give a .toml file or a built-in name: {available})")]
    NotACaseFile {
        path: String,
        what: &'static str,
        available: String,
    },
    #[error("'{name}' is neither a case file nor a built-in case (built-in: {available})")]
    UnknownCase { name: String, available: String },
    #[error("{origin}:{line}:{column}: {message} (at `{snippet}`)")]
    Syntax {
        origin: String,
        line: usize,
        column: usize,
        snippet: String,
        message: String,
    },
    /// `arg` is what the user typed: `--set key=value`, or a flag such as `--n-modes 5`.
    #[error("{arg}: {message}")]
    Override { arg: String, message: String },
    #[error("{origin}{}: {key} = {value}: {reason}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Invalid {
        origin: String,
        line: Option<usize>,
        key: String,
        value: String,
        reason: String,
    },
}

/// 1-based line and column of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map(|p| offset - p).unwrap_or(offset + 1);
    (line, column)
}

/// A toml error as one line: the message's first line, where, and the text there.
pub fn from_toml(origin: &str, text: &str, e: &toml::de::Error) -> CaseError {
    let span = e.span().unwrap_or(0..0);
    let (line, column) = line_col(text, span.start);
    let line_text = text.lines().nth(line.saturating_sub(1)).unwrap_or("").trim();
    let message = e.message().lines().next().unwrap_or("invalid TOML").trim().to_string();
    CaseError::Syntax {
        origin: origin.to_string(),
        line,
        column,
        snippet: line_text.to_string(),
        message,
    }
}
