//! The handlers of the `deposit` commands, one file per subcommand (the
//! binary, `src/main.rs`, parses the command line with clap and dispatches
//! here), and the options they share ([`args`]). Each handler prints what
//! the library built; nothing here computes a number.

pub mod analyse;
pub mod args;
pub mod bench;
pub mod check;
pub mod compare;
pub mod convergence;
pub mod run;
pub mod sweep;
pub mod validate;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;

use crate::io::progress::line_to_stderr;
use crate::run::control::{EXIT_INTERRUPTED, Interrupted};
use crate::run::repeats::AlreadyFinished;
use crate::scene::{ValidScene, load_scene};

/// Writes to standard output, ignoring a closed pipe (`deposit check x | head`).
pub fn emit(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

/// The scene of a command: the file given, or the built-in default.
pub fn load(path: Option<&PathBuf>) -> Result<ValidScene> {
    Ok(load_scene(path.map(|p| p.as_path()))?)
}

/// The exit code of a command's result, its error printed: 75 for a run or
/// sweep stopped with a checkpoint (to be resumed), 0 for a run another
/// process already finished, 1 for every other error.
pub fn exit_code(result: Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e)
            if e.downcast_ref::<Interrupted>().is_some()
                || e.downcast_ref::<crate::studies::sweep::SweepStopped>()
                    .is_some() =>
        {
            line_to_stderr(&printable(&format!("{e:#}")));
            ExitCode::from(EXIT_INTERRUPTED as u8)
        }
        Err(e) if e.downcast_ref::<AlreadyFinished>().is_some() => {
            line_to_stderr(&printable(&format!("{e:#}")));
            ExitCode::SUCCESS
        }
        Err(e) => {
            line_to_stderr(&format!("error: {}", printable(&format!("{e:#}"))));
            ExitCode::FAILURE
        }
    }
}

/// An error message safe for a terminal: a file name's control characters
/// (an escape sequence that clears the screen) and bidirectional overrides
/// escaped, as `--set`'s echoes are; its line breaks kept; a word (a path)
/// longer than [`LONGEST_WORD`] characters cut in its middle, so that a
/// 10,000-character path reads as its start and end.
fn printable(message: &str) -> String {
    let lines: Vec<String> = message
        .split('\n')
        .map(|line| crate::scene::text::sanitize(&shorten_long_words(line), usize::MAX))
        .collect();
    lines.join("\n")
}

/// The longest word of an error message shown whole, in characters.
const LONGEST_WORD: usize = 300;

/// `line` with every word over [`LONGEST_WORD`] characters kept as its first
/// 150 and last 100, the cut said with its length.
fn shorten_long_words(line: &str) -> String {
    let words = line.split(' ').map(|word| {
        let count = word.chars().count();
        if count <= LONGEST_WORD {
            return word.to_string();
        }
        let head: String = word.chars().take(150).collect();
        let tail: String = word.chars().skip(count - 100).collect();
        format!("{head}...({} characters cut)...{tail}", count - 250)
    });
    words.collect::<Vec<_>>().join(" ")
}
