//! A scene error, located: the file, the field, its line and column, what
//! is wrong and what would be valid.

use std::fmt;

/// A scene error: where, which field, what is wrong and what would be valid.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    /// The scene file (or the built-in scene's name).
    pub file: String,
    /// Dotted path of the field, when known (`droplet.contact_angle_deg`).
    pub field: Option<String>,
    /// 1-based line and column, when known.
    pub location: Option<(usize, usize)>,
    /// What is wrong and what would be valid.
    pub message: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some((line, col)) = self.location {
            write!(f, ":{line}:{col}")?;
        }
        write!(f, ": ")?;
        if let Some(field) = &self.field {
            write!(f, "field `{field}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for SceneError {}

/// Finds the line and column of the last path component of `field` in `source`,
/// searching after the earlier components (best effort: RON keeps no spans
/// after parsing).
pub(super) fn locate(source: &str, field: &str) -> Option<(usize, usize)> {
    let mut from = 0;
    for part in field.split('.') {
        let found = find_key(&source[from..], part)?;
        from += found;
    }
    let line = source[..from].matches('\n').count() + 1;
    let col = from - source[..from].rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
    Some((line, col))
}

/// Byte offset of `key` used as a field name (`key:`), outside comments.
fn find_key(text: &str, key: &str) -> Option<usize> {
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let code = line.split("//").next().unwrap_or("");
        let mut search = 0;
        while let Some(pos) = code[search..].find(key) {
            let start = search + pos;
            let end = start + key.len();
            let before_ok = start == 0 || !is_ident(code.as_bytes()[start - 1]);
            let after = code[end..].trim_start();
            if before_ok
                && after.starts_with(':')
                && (end == code.len() || !is_ident(code.as_bytes()[end]))
            {
                return Some(offset + start);
            }
            search = end;
        }
        offset += line.len();
    }
    None
}

fn is_ident(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

pub(super) fn field_error(origin: &str, source: &str, field: &str, message: String) -> SceneError {
    SceneError {
        file: origin.to_string(),
        field: Some(field.to_string()),
        location: locate(source, field),
        message,
    }
}
