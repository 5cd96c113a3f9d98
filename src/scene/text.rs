//! Text helpers of the scene errors: reading a scene file safely, showing
//! numbers and echoed text readably, and finding which field a parse error
//! points at.

use std::io::Read;
use std::path::Path;

/// The largest scene or sweep file read, bytes (scenes are a few hundred).
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// Reads a small text file `deposit` reads (a scene, a sweep, a summary, a
/// run's records): a regular file (not a folder, device, pipe or link to
/// one, which could block or never end) of at most [`MAX_FILE_BYTES`],
/// UTF-8, a leading byte-order mark dropped. Errors say what is wrong as a
/// clause ("it is not UTF-8 text ..."), without the path: the caller adds it.
pub fn read_text_file(path: &Path) -> Result<String, String> {
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err("it is a folder, device or pipe, not a regular file".into());
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(format!(
            "it is {} bytes, more than such a file can be ({MAX_FILE_BYTES} bytes at most): is it the right file?",
            meta.len()
        ));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| e.to_string())?;
    let text = String::from_utf8(bytes).map_err(|e| {
        format!(
            "it is not UTF-8 text (byte {} is invalid)",
            e.utf8_error().valid_up_to()
        )
    })?;
    Ok(text
        .strip_prefix('\u{feff}')
        .map(str::to_string)
        .unwrap_or(text))
}

/// A number as a person would write it: plainly when moderate, in
/// exponent form when very large or small (`1e308`, not 309 digits).
pub fn show_number(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `text` safe to echo in a message: control characters escaped, cut to
/// `max` characters.
pub fn sanitize(text: &str, max: usize) -> String {
    let mut out: String = text
        .chars()
        .take(max)
        .flat_map(|c| {
            if c.is_control() {
                c.escape_default().collect::<Vec<_>>()
            } else {
                vec![c]
            }
        })
        .collect();
    if text.chars().count() > max {
        out.push_str("...");
    }
    out
}

/// The dotted path of the field whose value holds the 1-based `line` and
/// `col` of `source` (a RON struct), if any: `particles.count` for an error
/// inside `particles: (count: -1)`. Comments and strings are skipped.
pub fn field_path_at(source: &str, line: usize, col: usize) -> Option<String> {
    let offset = offset_of(source, line, col)?;
    let mut stack: Vec<Option<String>> = vec![None];
    let mut word = String::new();
    let mut chars = source[..offset].char_indices().peekable();
    while let Some((_, c)) = chars.next() {
        match c {
            '/' if chars.peek().map(|p| p.1) == Some('/') => {
                for (_, c) in chars.by_ref() {
                    if c == '\n' {
                        break;
                    }
                }
            }
            '/' if chars.peek().map(|p| p.1) == Some('*') => {
                let mut last = ' ';
                for (_, c) in chars.by_ref() {
                    if last == '*' && c == '/' {
                        break;
                    }
                    last = c;
                }
            }
            '"' => {
                let mut escaped = false;
                for (_, c) in chars.by_ref() {
                    if !escaped && c == '"' {
                        break;
                    }
                    escaped = !escaped && c == '\\';
                }
            }
            ':' if !word.is_empty() => {
                *stack.last_mut().expect("never empty") = Some(std::mem::take(&mut word));
            }
            '(' | '[' | '{' => {
                word.clear();
                stack.push(None);
            }
            ')' | ']' | '}' => {
                word.clear();
                if stack.len() > 1 {
                    stack.pop();
                }
            }
            ',' => {
                word.clear();
                *stack.last_mut().expect("never empty") = None;
            }
            c if c.is_alphanumeric() || c == '_' => word.push(c),
            _ => word.clear(),
        }
    }
    let parts: Vec<&str> = stack.iter().flatten().map(String::as_str).collect();
    (!parts.is_empty()).then(|| parts.join("."))
}

/// Byte offset of the 1-based `line` and `col` (characters) in `source`.
fn offset_of(source: &str, line: usize, col: usize) -> Option<usize> {
    let start: usize = source
        .split_inclusive('\n')
        .take(line.checked_sub(1)?)
        .map(str::len)
        .sum();
    let rest = source.get(start..)?;
    let within = rest
        .char_indices()
        .nth(col.saturating_sub(1))
        .map_or(rest.len(), |(i, _)| i);
    Some(start + within)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_field_of_an_error_position_is_found() {
        let src = "Scene(\n  // particles: no\n  name: \"a,(b\",\n  particles: (count: -1, radius_um: 0.35),\n)";
        assert_eq!(
            field_path_at(src, 4, 22).as_deref(),
            Some("particles.count")
        );
        assert_eq!(
            field_path_at(src, 4, 37).as_deref(),
            Some("particles.radius_um")
        );
        assert_eq!(field_path_at(src, 3, 9).as_deref(), Some("name"));
        assert_eq!(field_path_at(src, 1, 1), None);
    }

    #[test]
    fn numbers_and_echoes_are_readable() {
        assert_eq!(show_number(1e308), "1e308");
        assert_eq!(show_number(0.35), "0.35");
        assert_eq!(show_number(-1e-300), "-1e-300");
        assert_eq!(show_number(f64::INFINITY), "inf");
        assert_eq!(sanitize("a\u{7}b", 10), "a\\u{7}b");
        assert_eq!(sanitize("abcdef", 3), "abc...");
    }
}
