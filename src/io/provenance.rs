//! Which program wrote an output: its version and the commit of the source
//! it was built from, taken at build time by `build.rs` (marked dirty when
//! the program's sources differed from that commit). `scene.ron`,
//! `summary.json`, the GSD frames and the PNG and SVG pictures record it; a run
//! carried through several processes records the program of each part, so
//! that a resume after a rebuild (which the scene's fingerprint allows: the
//! commit is not in it) says that the code changed between the parts.

use std::path::Path;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

/// The crate's version (`Cargo.toml`).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// `deposit --version`'s line after the name: the version, the commit and
/// whether the build had uncommitted changes (or that no commit is known).
pub const VERSION_LINE: &str = env!("DEPOSIT_VERSION_LINE");

/// This build's commit as one word (see [`Program::commit_label`]).
pub const COMMIT_LABEL: &str = env!("DEPOSIT_COMMIT_LABEL");

/// The program that wrote an output.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Program {
    /// The crate's version.
    pub version: String,
    /// The full hash of the commit the program was built from; `None`
    /// when the build had no git repository and no `DEPOSIT_SOURCE_COMMIT`.
    pub commit: Option<String>,
    /// Whether the program's sources differed from that commit; `None`
    /// when that is not known (no git at build time).
    pub dirty: Option<bool>,
    /// How the commit was learnt, in words.
    pub commit_from: String,
}

impl Program {
    /// This program, as built.
    pub fn this() -> Self {
        let commit = env!("DEPOSIT_COMMIT");
        let dirty = match env!("DEPOSIT_DIRTY") {
            "true" => Some(true),
            "false" => Some(false),
            _ => None,
        };
        let commit_from = match env!("DEPOSIT_COMMIT_SOURCE") {
            "git" => "git, at build time",
            "DEPOSIT_SOURCE_COMMIT" => {
                "the DEPOSIT_SOURCE_COMMIT variable at build time (no git repository): uncommitted changes unknown"
            }
            _ => {
                "unknown: built without git (from a source archive, such as a wheel built from an sdist) and without DEPOSIT_SOURCE_COMMIT"
            }
        };
        Self {
            version: VERSION.to_string(),
            commit: (!commit.is_empty()).then(|| commit.to_string()),
            dirty,
            commit_from: commit_from.to_string(),
        }
    }

    /// The commit as one word: its hash, `-dirty` after it for a build with
    /// uncommitted changes, or `unknown`.
    pub fn commit_label(&self) -> String {
        match (&self.commit, self.dirty) {
            (Some(c), Some(true)) => format!("{c}-dirty"),
            (Some(c), _) => c.clone(),
            (None, _) => "unknown".into(),
        }
    }

    /// `deposit 0.1.0, commit <hash>` (with `-dirty`, or `unknown`).
    pub fn describe(&self) -> String {
        format!("deposit {}, commit {}", self.version, self.commit_label())
    }
}

/// The program of a run, and of each part of a run carried through several
/// processes (`deposit resume`): `summary.json`'s `program` block.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Provenance {
    /// The program that wrote these outputs.
    #[serde(flatten)]
    pub program: Program,
    /// The program of every process that worked on the run, in order (one
    /// entry for a run that never stopped).
    pub parts: Vec<Program>,
    /// Whether the program changed between the parts: `false` for one part
    /// or parts of one clean commit, `true` when two parts differ in version
    /// or commit, `null` when it cannot be told (a dirty or unknown build).
    pub code_changed_between_parts: Option<bool>,
}

impl Provenance {
    /// The record of a run whose parts were `parts` (this program's alone
    /// when empty).
    pub fn of_parts(mut parts: Vec<Program>) -> Self {
        let program = Program::this();
        if parts.is_empty() {
            parts.push(program.clone());
        }
        let first = &parts[0];
        let differs = parts
            .iter()
            .any(|p| p.version != first.version || p.commit != first.commit);
        let uncertain = parts.len() > 1
            && parts
                .iter()
                .any(|p| p.commit.is_none() || p.dirty != Some(false));
        let code_changed_between_parts = match (differs, uncertain) {
            (true, _) => Some(true),
            (false, true) => None,
            (false, false) => Some(false),
        };
        Self {
            program,
            parts,
            code_changed_between_parts,
        }
    }

    /// A warning for the run's log when the code changed (or may have)
    /// between the parts; `None` otherwise.
    pub fn warning(&self) -> Option<String> {
        let parts: Vec<String> = self.parts.iter().map(Program::describe).collect();
        let list = parts.join("; then ");
        match self.code_changed_between_parts {
            Some(true) => Some(format!(
                "warning: the code changed between the parts of this run ({list}); summary.json's `program.parts` records each"
            )),
            None => Some(format!(
                "warning: the parts of this run were made by builds whose code cannot be compared ({list}: a build with uncommitted changes or an unknown commit); summary.json's `program.parts` records each"
            )),
            Some(false) => None,
        }
    }
}

/// The file of a run's `checkpoint/` folder that lists, one JSON line each,
/// the program of every process that worked on the run.
pub const PARTS_FILE: &str = "programs";

/// Appends this program to the parts of the run whose checkpoint folder is
/// `checkpoints`; returns the run's provenance so far, this part included.
pub fn record_part(checkpoints: &Path) -> Result<Provenance> {
    use std::io::Write;
    let path = checkpoints.join(PARTS_FILE);
    let mut parts = parts_of(checkpoints);
    let this = Program::this();
    let line = serde_json::to_string(&this).context("cannot encode the program record")?;
    std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .and_then(|mut f| writeln!(f, "{line}"))
        .with_context(|| format!("cannot write {}", path.display()))?;
    parts.push(this);
    Ok(Provenance::of_parts(parts))
}

/// [`record_part`], with its warning (a change of code between the parts,
/// or a record that cannot be written) on stderr: the run's log.
pub fn record_part_and_warn(checkpoints: &Path) {
    match record_part(checkpoints) {
        Ok(record) => record.warning().into_iter().for_each(|w| eprintln!("{w}")),
        Err(e) => eprintln!("warning: {e:#} (summary.json will not list this part)"),
    }
}

/// The programs recorded in `checkpoints` (none for a run folder without
/// the record, or lines that cannot be read: a lost record loses only the
/// history, never the run).
pub fn parts_of(checkpoints: &Path) -> Vec<Program> {
    let text =
        crate::scene::text::read_text_file(&checkpoints.join(PARTS_FILE)).unwrap_or_default();
    text.lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

/// The PNG text chunks that name the program: `Software` (the registered
/// keyword), and its version and commit apart.
fn png_text(program: &Program) -> [(&'static str, String); 3] {
    [
        ("Software", program.describe()),
        ("deposit version", program.version.clone()),
        ("deposit commit", program.commit_label()),
    ]
}

/// One PNG chunk: length, type, data and the CRC of type and data.
fn png_chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
    let mut crc = crc32fast::Hasher::new();
    crc.update(kind);
    crc.update(data);
    let mut chunk = Vec::with_capacity(data.len() + 12);
    chunk.extend_from_slice(&(data.len() as u32).to_be_bytes());
    chunk.extend_from_slice(kind);
    chunk.extend_from_slice(data);
    chunk.extend_from_slice(&crc.finalize().to_be_bytes());
    chunk
}

const PNG_SIGNATURE: &[u8; 8] = b"\x89PNG\r\n\x1a\n";

/// The chunks of a PNG file, as (type, whole chunk bytes); `None` when it is
/// no well-formed PNG.
fn png_chunks(bytes: &[u8]) -> Option<Vec<([u8; 4], &[u8])>> {
    let mut rest = bytes.strip_prefix(PNG_SIGNATURE)?;
    let mut chunks = Vec::new();
    while !rest.is_empty() {
        let length = u32::from_be_bytes(rest.get(0..4)?.try_into().ok()?) as usize;
        let end = length.checked_add(12)?;
        let kind: [u8; 4] = rest.get(4..8)?.try_into().ok()?;
        chunks.push((kind, rest.get(..end)?));
        rest = &rest[end..];
    }
    Some(chunks)
}

/// The `tEXt` entries (keyword, text) of a PNG file's bytes.
pub fn png_text_entries(bytes: &[u8]) -> Vec<(String, String)> {
    png_chunks(bytes)
        .unwrap_or_default()
        .into_iter()
        .filter(|(kind, _)| kind == b"tEXt")
        .filter_map(|(_, chunk)| {
            let data = &chunk[8..chunk.len() - 4];
            let nul = data.iter().position(|&b| b == 0)?;
            let latin1 = |b: &[u8]| b.iter().map(|&c| c as char).collect::<String>();
            Some((latin1(&data[..nul]), latin1(&data[nul + 1..])))
        })
        .collect()
}

/// Writes this program's text chunks into the PNG at `path`, right after
/// its header, replacing any it had (the pixels are untouched).
pub fn stamp_png(path: &Path) -> Result<()> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let chunks = png_chunks(&bytes)
        .with_context(|| format!("{} is not a well-formed PNG", path.display()))?;
    let ours = png_text(&Program::this());
    let is_ours = |chunk: &[u8]| {
        ours.iter().any(|(key, _)| {
            let data = &chunk[8..];
            data.starts_with(key.as_bytes()) && data.get(key.len()) == Some(&0)
        })
    };
    let mut out = Vec::with_capacity(bytes.len() + 256);
    out.extend_from_slice(PNG_SIGNATURE);
    for (kind, chunk) in chunks {
        if &kind == b"tEXt" && is_ours(chunk) {
            continue;
        }
        out.extend_from_slice(chunk);
        if &kind == b"IHDR" {
            for (key, text) in &ours {
                // tEXt is Latin-1: a commit hash and a version are ASCII.
                let data = [key.as_bytes(), &[0], text.as_bytes()].concat();
                out.extend(png_chunk(b"tEXt", &data));
            }
        }
    }
    std::fs::write(path, out).with_context(|| format!("cannot write {}", path.display()))
}

/// The `id` of the `<metadata>` element that names the program in an SVG:
/// how a stamp finds its own to replace it.
pub const SVG_METADATA_ID: &str = "deposit-program";

/// The SVG element that names `program`, as the PNG's `Software` text does:
/// `<metadata id="deposit-program">deposit 0.1.0, commit <hash></metadata>`
/// (XML-escaped, though a version and a commit label are plain ASCII).
fn svg_metadata(program: &Program) -> String {
    let text = program
        .describe()
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    format!("<metadata id=\"{SVG_METADATA_ID}\">{text}</metadata>")
}

/// `svg` with this program's `<metadata>` as the root's first child, in
/// place of any it had; `None` when it has no `<svg ...>` root.
fn stamped_svg(svg: &str, program: &Program) -> Option<String> {
    let mut text = svg.to_string();
    let open = format!("\n<metadata id=\"{SVG_METADATA_ID}\">");
    if let Some(start) = text.find(&open) {
        let close = "</metadata>";
        let end = start + text[start..].find(close)? + close.len();
        text.replace_range(start..end, "");
    }
    let root = text.find("<svg")?;
    let after = root + text[root..].find('>')? + 1;
    if text[..after].ends_with("/>") {
        return None;
    }
    text.insert_str(after, &format!("\n{}", svg_metadata(program)));
    Some(text)
}

/// Writes this program's `<metadata>` into the SVG at `path` (replacing
/// any it had; the drawing is untouched).
pub fn stamp_svg(path: &Path) -> Result<()> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let stamped = stamped_svg(&text, &Program::this())
        .with_context(|| format!("{} is not an SVG drawing (no <svg> root)", path.display()))?;
    std::fs::write(path, stamped).with_context(|| format!("cannot write {}", path.display()))
}

/// Stamps every PNG and SVG directly in `dir` (a run's, a sweep's or an
/// analysis' output folder) with this program.
pub fn stamp_pictures_in(dir: &Path) -> Result<()> {
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("cannot list {}", dir.display()))?;
    for entry in entries.flatten() {
        let path = entry.path();
        if !path.is_file() {
            continue;
        }
        match path.extension().and_then(|e| e.to_str()) {
            Some("png") => stamp_png(&path)?,
            Some("svg") => stamp_svg(&path)?,
            _ => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_program_names_its_version_and_a_commit_or_says_it_has_none() {
        let p = Program::this();
        assert_eq!(p.version, VERSION);
        match &p.commit {
            Some(c) => assert!(c.len() >= 7 && c.chars().all(|c| c.is_ascii_hexdigit())),
            None => assert!(p.commit_from.starts_with("unknown")),
        }
        assert!(VERSION_LINE.starts_with(VERSION));
        assert!(VERSION_LINE.contains("commit"));
        assert_eq!(p.commit_label(), COMMIT_LABEL);
    }

    fn part(version: &str, commit: Option<&str>, dirty: Option<bool>) -> Program {
        Program {
            version: version.into(),
            commit: commit.map(str::to_string),
            dirty,
            commit_from: "git, at build time".into(),
        }
    }

    #[test]
    fn a_change_of_code_between_parts_is_said_and_one_commit_is_not() {
        let a = part("0.1.0", Some("aaaa"), Some(false));
        let b = part("0.1.0", Some("bbbb"), Some(false));
        let same = Provenance::of_parts(vec![a.clone(), a.clone()]);
        assert_eq!(same.code_changed_between_parts, Some(false));
        assert!(same.warning().is_none());
        let changed = Provenance::of_parts(vec![a.clone(), b]);
        assert_eq!(changed.code_changed_between_parts, Some(true));
        assert!(
            changed
                .warning()
                .unwrap()
                .contains("aaaa; then deposit 0.1.0, commit bbbb")
        );
        let dirty = part("0.1.0", Some("aaaa"), Some(true));
        let unsure = Provenance::of_parts(vec![a, dirty]);
        assert_eq!(unsure.code_changed_between_parts, None);
        assert!(unsure.warning().is_some());
    }

    #[test]
    fn parts_are_recorded_line_by_line_and_survive_a_damaged_line() {
        let dir = std::env::temp_dir().join(format!("deposit-parts-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let first = record_part(&dir).unwrap();
        assert_eq!(first.parts.len(), 1);
        std::fs::OpenOptions::new()
            .append(true)
            .open(dir.join(PARTS_FILE))
            .and_then(|mut f| std::io::Write::write_all(&mut f, b"{not json\n"))
            .unwrap();
        let second = record_part(&dir).unwrap();
        assert_eq!(second.parts.len(), 2);
        assert_eq!(second.parts[0], Program::this());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_stamped_png_names_the_program_once_and_keeps_its_pixels() {
        let dir = std::env::temp_dir().join(format!("deposit-stamp-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.png");
        let files = crate::io::plot::PictureFiles::png_only(&path);
        crate::io::plot::write_profile_png(files, "t", &[]).unwrap();
        let before = std::fs::read(&path).unwrap();
        stamp_png(&path).unwrap();
        stamp_png(&path).unwrap();
        let after = std::fs::read(&path).unwrap();
        let text = png_text_entries(&after);
        let program = Program::this();
        assert_eq!(
            text,
            vec![
                ("Software".to_string(), program.describe()),
                ("deposit version".to_string(), program.version.clone()),
                ("deposit commit".to_string(), program.commit_label()),
            ]
        );
        // The image data chunks are the same bytes.
        let data = |b: &[u8]| -> Vec<Vec<u8>> {
            png_chunks(b)
                .unwrap()
                .into_iter()
                .filter(|(k, _)| k == b"IDAT" || k == b"IHDR")
                .map(|(_, c)| c.to_vec())
                .collect()
        };
        assert_eq!(data(&before), data(&after));
        assert!(stamp_png(&dir.join("missing.png")).is_err());
        std::fs::write(dir.join("bad.png"), b"\x89PNG\r\n\x1a\nxx").unwrap();
        assert!(stamp_png(&dir.join("bad.png")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_stamped_svg_names_the_program_once_and_keeps_its_drawing() {
        let drawing = "<svg width=\"4\" height=\"2\" xmlns=\"http://www.w3.org/2000/svg\">\n<rect x=\"0\"/>\n</svg>\n";
        let a = part("0.1.0", Some("aaaa"), Some(false));
        let once = stamped_svg(drawing, &a).unwrap();
        assert_eq!(
            once,
            drawing.replacen(
                "svg\">",
                "svg\">\n<metadata id=\"deposit-program\">deposit 0.1.0, commit aaaa</metadata>",
                1
            )
        );
        // Stamped again by another build: its own metadata, once.
        let b = part("0.2.0", Some("bbbb"), Some(true));
        let twice = stamped_svg(&once, &b).unwrap();
        assert_eq!(twice, stamped_svg(drawing, &b).unwrap());
        assert_eq!(twice.matches("<metadata").count(), 1);
        assert!(twice.contains(">deposit 0.2.0, commit bbbb-dirty</metadata>"));
        assert_eq!(stamped_svg("<html></html>", &a), None);
        assert_eq!(stamped_svg("<svg/>", &a), None);
    }
}
