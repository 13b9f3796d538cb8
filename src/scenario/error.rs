//! Errors of scenario files: each names the file, the field and the bad value.

use std::path::PathBuf;

/// A bad scenario: `file: field: message`.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{file}: {field}: {message}")]
pub struct ScenarioError {
    pub file: PathBuf,
    /// Dotted field path (`path.radius`), or `line N` for syntax errors.
    pub field: String,
    pub message: String,
}

impl ScenarioError {
    /// An error in `file` at `field` (a dotted scenario key) with its `message`.
    pub fn new(
        file: &std::path::Path,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        // A field names a key of the file, which may hold a newline or an escape sequence
        // (`[controller."a\nb"]`): shown escaped, so the error stays one line (issue 39 item
        // 14); the message's own control characters are escaped where it is printed.
        let field: String = field.into();
        let field = if field.chars().any(char::is_control) {
            field
                .chars()
                .flat_map(|c| {
                    if c.is_control() {
                        c.escape_debug().collect::<Vec<_>>()
                    } else {
                        vec![c]
                    }
                })
                .collect()
        } else {
            field
        };
        let message: String = message.into();
        let message = if message.contains('\n') {
            message.replace('\n', "\\n")
        } else {
            message
        };
        ScenarioError {
            file: file.to_path_buf(),
            field,
            message,
        }
    }

    /// From a TOML deserialisation error: the line, and the message on one line.
    pub fn from_toml(file: &std::path::Path, text: &str, e: &toml::de::Error) -> Self {
        let line = e
            .span()
            .map(|sp| text[..sp.start.min(text.len())].matches('\n').count() + 1);
        let snippet = line
            .and_then(|l| text.lines().nth(l - 1))
            .map(|s| {
                let s = s.trim();
                // A long line (a hostile file) is cut to its first 80 characters.
                match s.char_indices().nth(80) {
                    Some((i, _)) => format!(" (`{}…`)", &s[..i]),
                    None => format!(" (`{s}`)"),
                }
            })
            .unwrap_or_default();
        let message: String = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
        ScenarioError::new(
            file,
            line.map_or("toml".to_string(), |l| format!("line {l}")),
            format!("{message}{snippet}"),
        )
    }
}
